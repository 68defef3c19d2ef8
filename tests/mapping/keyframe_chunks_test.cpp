#include "mapping/keyframe_chunks.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "map/elevation_map.h"
#include "map/map_io.h"
#include "map/map_metrics.h"
#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap::mapping {
namespace {

namespace fs = std::filesystem;

// 12 s of lunar_team, one per process, removed when the process ends.
struct TempRecording {
  fs::path dir =
      fs::temp_directory_path() / ("cmap_keyframe_chunks_test_" + std::to_string(::getpid()));
  Dataset dataset;
  TempRecording() {
    auto scenario = sim::LoadScenario(
        (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->duration_s = 12.0;
    scenario->world.size_m = 200;
    fs::remove_all(dir);
    sim::SimulationOptions options;
    options.out_dir = dir.string();
    EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
    auto read = ReadDataset(dir.string());
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    if (read.ok()) dataset = std::move(*read);
  }
  ~TempRecording() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const TempRecording& Recording() {
  static const TempRecording recording;
  return recording;
}

const RobotDataset& Reu1() { return Recording().dataset.robots.at(0); }

TEST(ScansNearKeyframe, AreTheWindowAboutTheKeyframeInItsFrame) {
  const RobotDataset& robot = Reu1();
  KeyframeChunkOptions options;  // 1 s at 10 Hz: scans 45..54 about scan 50 (5 s)
  const std::vector<ScanNearKeyframe> scans = ScansNearKeyframe(robot, 50, options);
  ASSERT_EQ(scans.size(), 10u);
  EXPECT_EQ(scans.front().scan, 45);
  EXPECT_EQ(scans.back().scan, 54);
  const ScanNearKeyframe& own = scans[5];
  ASSERT_EQ(own.scan, 50);
  EXPECT_LT(TranslationDistance(own.T_keyframe_sensor, robot.sensor.T_body_sensor), 1e-9);
  EXPECT_LT(RotationAngle(own.T_keyframe_sensor, robot.sensor.T_body_sensor), 1e-9);
  options.scan_stride = 2;
  const std::vector<ScanNearKeyframe> strided = ScansNearKeyframe(robot, 50, options);
  ASSERT_EQ(strided.size(), 5u);
  EXPECT_EQ(strided.front().scan, 46);
  EXPECT_EQ(strided[2].scan, 50);
  // At the start of the recording the window is cut, not shifted.
  EXPECT_EQ(ScansNearKeyframe(robot, 0, KeyframeChunkOptions{}).size(), 5u);
}

// The chunks of every vertex, placed at `T_world_frame(key)`, fused.
map::ElevationGrid ElevationAt(const std::vector<map::MapChunk>& chunks,
                               const std::function<Pose3(const map::MapChunk&)>& T_world_frame) {
  auto elevation = map::ElevationMap::Create({});
  EXPECT_TRUE(elevation.ok());
  for (const map::MapChunk& c : chunks)
    EXPECT_TRUE(elevation->AddChunk({&c, T_world_frame(c), Eigen::Vector3d::Zero(), std::nullopt}).ok());
  return elevation->ToGrid();
}

// At ground-truth poses the chunks rebuild the true terrain to a few centimetres;
// read as if they were in the sensor frame (1.2 m off), they do not.
TEST(BuildKeyframeChunk, AtTrueKeyframePosesMatchesTheTrueTerrain) {
  const RobotDataset& robot = Reu1();
  std::vector<map::MapChunk> chunks;
  for (std::uint64_t k = 0; k <= 11; ++k) {
    auto chunk = BuildKeyframeChunk(robot, MakeKey(robot.id, k), double(k), {});
    ASSERT_TRUE(chunk.ok()) << chunk.status().ToString();
    EXPECT_EQ(chunk->keyframe, MakeKey(robot.id, k));
    EXPECT_NEAR(chunk->stamp_s, double(k), 1e-9);
    EXPECT_GT(chunk->size(), 5000);
    chunks.push_back(std::move(*chunk));
  }
  auto truth = map::ReadElevationGeoTiff(
      (Recording().dir / Recording().dataset.groundtruth_elevation).string());
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  auto body = [&](const map::MapChunk& c) {
    return robot.groundtruth[std::size_t(ScanAtStamp(robot, c.stamp_s))].T_world_body;
  };
  auto sensor = [&](const map::MapChunk& c) { return body(c) * robot.sensor.T_body_sensor; };
  auto right = map::CompareElevation(ElevationAt(chunks, body), *truth);
  auto wrong = map::CompareElevation(ElevationAt(chunks, sensor), *truth);
  ASSERT_TRUE(right.ok() && wrong.ok());
  EXPECT_GT(right->cells_compared, 20000);
  EXPECT_LT(right->rmse_m, 0.1);  // measured 0.057: cell averages of rough ground against centres
  EXPECT_GT(wrong->rmse_m, 0.8);
}

TEST(BuildKeyframeChunk, RefusesAnotherRobotsKeyAndAStampWithoutScan) {
  const RobotDataset& robot = Reu1();
  EXPECT_EQ(BuildKeyframeChunk(robot, MakeKey(robot.id + 1, 3), 3.0, {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildKeyframeChunk(robot, MakeKey(robot.id, 500), 500.0, {}).status().code(),
            StatusCode::kNotFound);
  KeyframeChunkOptions bad;
  bad.scan_stride = 0;
  EXPECT_EQ(BuildKeyframeChunk(robot, MakeKey(robot.id, 3), 3.0, bad).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cmap::mapping
