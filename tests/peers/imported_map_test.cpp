// Issue 14's round trips at the level a user sees: a simulated recording exported, imported
// back with `cmap import`'s libraries, and `cmap map` run on both datasets.
//  * ROS 1 bags, robot by robot (as ROS 1 robots record them, on UNIX clocks): the bag
//    carries the same scans, odometry, ground truth and detections, so the front ends must
//    choose the same keyframes, find the same separators and the team must land on the same
//    estimate; only the clock differs, by the bag's epoch.
//  * A KITTI folder of one lidar robot, its odometry given as a TUM file (KITTI has none):
//    KITTI's body frame is the velodyne and its world the velodyne at scan 0, so the rover's
//    lidar sits at its body's origin and estimates are compared in their first vertex's frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/rosbag_import.h"
#include "io/trajectory_io.h"
#include "importers/kitti_import.h"
#include "importers/kitti_sequence.h"
#include "cmap_command.h"
#include "io/rosbag_fixtures.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

constexpr double kEpochS = cmap::testing::kBagEpochS;

// Every robot of `original` through a bag into a new dataset at `dir`.
void ImportThroughBags(const Dataset& original, const fs::path& dir, const fs::path& bags) {
  fs::create_directories(bags);
  for (const RobotDataset& robot : original.robots) {
    const std::string bag = (bags / (robot.name + ".bag")).string();
    cmap::testing::WriteRobotBag(robot, bag);
    auto imported = ImportRosbag(bag, dir.string(), cmap::testing::ImportOptionsFor(robot));
    ASSERT_TRUE(imported.ok()) << robot.name << ": " << imported.status().ToString();
    EXPECT_EQ(imported->num_detections, static_cast<int>(robot.detections.size())) << robot.name;
  }
}

const nlohmann::json* RobotNamed(const nlohmann::json& robots, const std::string& name) {
  for (const auto& r : robots)
    if (r.value("name", "") == name) return &r;
  return nullptr;
}

// Same vertices at the same instants (the imported clock kEpochS later) and the same poses.
void ExpectSameEstimate(const fs::path& imported, const fs::path& original, const std::string& robot) {
  auto a = ReadTum((imported / robot / "estimate.tum").string());
  auto e = ReadTum((original / robot / "estimate.tum").string());
  ASSERT_TRUE(a.ok() && e.ok()) << robot << ": " << a.status().ToString() << " / " << e.status().ToString();
  ASSERT_EQ(a->size(), e->size()) << robot << ": a different number of keyframes";
  ASSERT_GT(e->size(), 10u) << robot;
  double worst_m = 0.0, worst_rad = 0.0;
  for (std::size_t i = 0; i < e->size(); ++i) {
    EXPECT_NEAR((*a)[i].stamp_s, (*e)[i].stamp_s + kEpochS, 1e-5) << robot << " vertex " << i;
    worst_m = std::max(worst_m, ((*a)[i].T_world_body.translation - (*e)[i].T_world_body.translation).norm());
    worst_rad = std::max(worst_rad, (*a)[i].T_world_body.rotation.angularDistance((*e)[i].T_world_body.rotation));
  }
  // Stamps near 1.7e9 s hold about 2e-7 s; the solver ends within its tolerance of one optimum.
  EXPECT_LT(worst_m, 1e-4) << robot;
  EXPECT_LT(worst_rad, 1e-5) << robot;
}

// Each robot's front end chose the same keyframes and made the same constraints.
void ExpectSameFrontEnds(const nlohmann::json& actual, const nlohmann::json& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("front end of robot " + expected[i]["robot"].dump());
    for (const char* count : {"robot", "vertices", "keyframes", "loop_closures", "detection_separators", "detections_skipped",
                              "team_matches", "scan_odometry_fused"}) {
      EXPECT_EQ(actual[i][count], expected[i][count]) << count;
    }
  }
}

// 48 s of lunar_team: every rover has seen another, so detections and loop closures shape
// the estimate. About 25 s on one core (simulation, bags, two `cmap map` runs).
TEST(ImportedMap, ATeamThroughRosBagsMapsAsTheOriginalRecordingDoes) {
  const cmap::testing::ScratchDir scratch("cmap_imported_map");
  const fs::path data = SimulateLunarTeam(scratch.path() / "original", 48.0);
  auto original = ReadDataset(data.string());
  ASSERT_TRUE(original.ok()) << original.status().ToString();
  ImportThroughBags(*original, scratch.path() / "imported", scratch.path() / "bags");
  if (HasFatalFailure()) return;

  const nlohmann::json e = RunCmapMap(data, scratch.path() / "original.log", scratch.path() / "original_run");
  const nlohmann::json a =
      RunCmapMap(scratch.path() / "imported", scratch.path() / "imported.log", scratch.path() / "imported_run");
  ASSERT_TRUE(a.is_object() && e.is_object());
  ASSERT_EQ(a["final"]["robots"].size(), 3u) << a["final"].dump(2);
  for (const auto& expected : e["final"]["robots"]) {
    const std::string name = expected.value("name", "");
    SCOPED_TRACE(name);
    const nlohmann::json* actual = RobotNamed(a["final"]["robots"], name);
    ASSERT_NE(actual, nullptr);
    ASSERT_TRUE(expected["ate_m"].is_number() && (*actual)["ate_m"].is_number()) << actual->dump();
    EXPECT_NEAR((*actual)["ate_m"].get<double>(), expected["ate_m"].get<double>(), 1e-4);
    // Dead reckoning from the true start: the start came through the bag's /tf_static.
    EXPECT_NEAR((*actual)["ate_odometry_m"].get<double>(), expected["ate_odometry_m"].get<double>(), 1e-6);
    EXPECT_EQ((*actual)["poses"], expected["poses"]);
    ExpectSameEstimate(scratch.path() / "imported_run", scratch.path() / "original_run", name);
  }
  ExpectSameFrontEnds(a["front_end"], e["front_end"]);
  for (const char* kind : {"detections", "loop_closures", "team_matches"}) {
    EXPECT_EQ(a["constraint_errors"][kind]["count"], e["constraint_errors"][kind]["count"]) << kind;
  }
  EXPECT_NEAR(a["final"]["chi2"].get<double>(), e["final"]["chi2"].get<double>(), 1e-6 * e["final"]["chi2"].get<double>());
  EXPECT_NEAR(a["map"]["voxels"].get<double>(), e["map"]["voxels"].get<double>(), 1e-3 * e["map"]["voxels"].get<double>());
}

// lunar_team's reu1 alone (a lidar rover, so no detections) for `duration_s`, its lidar
// moved to the body's origin.
fs::path SimulateOneLidarRover(const fs::path& dir, double duration_s) {
  auto scenario = sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->robots.resize(1);
  // The lidar at the body's origin: KITTI's body frame is the velodyne's, so only then do
  // both datasets describe one frame (a lever arm would move the scan-odometry gate).
  scenario->robots[0].sensor.T_body_sensor = Pose3();
  scenario->team.peers = {scenario->robots[0].name};
  scenario->duration_s = duration_s;
  scenario->world.size_m = 200;
  sim::SimulationOptions options;
  options.out_dir = dir.string();
  options.num_threads = 1;
  EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
  return dir;
}

// 48 s, its scan odometry fused into most steps. About 10 s on one core.
TEST(ImportedMap, ALidarRoverThroughAKittiFolderMapsAsTheOriginalRecordingDoes) {
  const cmap::testing::ScratchDir scratch("cmap_imported_kitti_map");
  const fs::path data = SimulateOneLidarRover(scratch.path() / "original", 48.0);
  auto original = ReadDataset(data.string());
  ASSERT_TRUE(original.ok()) << original.status().ToString();
  const RobotDataset& rover = original->robots.at(0);
  ASSERT_TRUE(importers::WriteKittiSequence((scratch.path() / "kitti").string(), rover).ok());
  const fs::path odometry = scratch.path() / "sensor_odometry.tum";
  ASSERT_TRUE(WriteTum(odometry.string(), rover.odometry).ok());
  importers::KittiImportOptions o;
  o.robot_name = rover.name;
  o.robot_id = rover.id;
  o.odometry_tum = odometry.string();
  auto imported = importers::ImportKittiSequence((scratch.path() / "kitti").string(),
                                                 (scratch.path() / "imported").string(), o);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();

  const nlohmann::json e = RunCmapMap(data, scratch.path() / "original.log", scratch.path() / "original_run");
  const nlohmann::json a =
      RunCmapMap(scratch.path() / "imported", scratch.path() / "imported.log", scratch.path() / "imported_run");
  ASSERT_TRUE(a.is_object() && e.is_object());
  ExpectSameFrontEnds(a["front_end"], e["front_end"]);
  ASSERT_GT(e["front_end"][0]["scan_odometry_fused"].get<int>(), 20) << "the scans shaped nothing to compare";
  auto est_a = ReadTum((scratch.path() / "imported_run" / rover.name / "estimate.tum").string());
  auto est_e = ReadTum((scratch.path() / "original_run" / rover.name / "estimate.tum").string());
  ASSERT_TRUE(est_a.ok() && est_e.ok());
  ASSERT_EQ(est_a->size(), est_e->size());
  // Each in its first vertex's frame: the KITTI world is the sensor at scan 0.
  const Pose3 T_a0 = est_a->front().T_world_body.Inverse();
  const Pose3 T_e0 = est_e->front().T_world_body.Inverse();
  double worst_m = 0.0;
  for (std::size_t i = 0; i < est_e->size(); ++i) {
    EXPECT_NEAR((*est_a)[i].stamp_s, (*est_e)[i].stamp_s, 1e-6) << "vertex " << i;
    const Pose3 a_i = T_a0 * (*est_a)[i].T_world_body;
    const Pose3 e_i = T_e0 * (*est_e)[i].T_world_body;
    worst_m = std::max(worst_m, (a_i.translation - e_i.translation).norm());
  }
  EXPECT_LT(worst_m, 1e-4);
  const nlohmann::json& ra = a["final"]["robots"][0];
  const nlohmann::json& re = e["final"]["robots"][0];
  ASSERT_TRUE(ra["ate_m"].is_number() && re["ate_m"].is_number()) << a["final"].dump(2);
  EXPECT_NEAR(ra["ate_m"].get<double>(), re["ate_m"].get<double>(), 1e-4);
  EXPECT_NEAR(a["final"]["chi2"].get<double>(), e["final"]["chi2"].get<double>(), 1e-6 * e["final"]["chi2"].get<double>());
}

}  // namespace
}  // namespace cmap::peers
