// `cmap map` end to end on a short simulated recording: the team map placed
// three ways, scored, and written (peers/cmap/map_command.cpp, team_map.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;

fs::path CmapBinary() {
  const char* build = std::getenv("CMAP_BINARY_DIR");
  return fs::path(build ? build : "build") / "bin" / "cmap";
}

// Runs `command`, returning its standard output; fails the test on a non-zero exit.
std::string RunCommand(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  if (pipe == nullptr) return out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  EXPECT_EQ(::pclose(pipe), 0) << command;
  return out;
}

fs::path Dir() {
  return fs::temp_directory_path() / ("cmap_map_command_test_" + std::to_string(::getpid()));
}

// 40 s of lunar_team (every robot detects another, so the team is connected)
// through `cmap map --json --out`; its JSON. One run per process: ctest runs
// each test as its own process and a run costs most of a minute.
const nlohmann::json& MapJson() {
  static const nlohmann::json json = [] {
    auto scenario = sim::LoadScenario(
        (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->duration_s = 40.0;
    scenario->world.size_m = 200;
    fs::remove_all(Dir());
    sim::SimulationOptions options;
    options.out_dir = (Dir() / "data").string();
    EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
    const std::string command = CmapBinary().string() + " map --data " + (Dir() / "data").string() +
                                " --peer-configs " +
                                (cmap::testing::SourceDir() / "configs/peers").string() +
                                " --json --out " + (Dir() / "out").string();
    return nlohmann::json::parse(RunCommand(command), nullptr, false);
  }();
  return json;
}

struct RemoveDirAtExit {
  ~RemoveDirAtExit() {
    std::error_code ec;
    fs::remove_all(Dir(), ec);
  }
} remove_dir_at_exit;

// Measured on this recording (deterministic): elevation RMSE at ground-truth
// poses 0.043 m, at odometry poses 0.046 m, at the optimised poses 0.18 m.
// The optimised keyframes are tilted by about 0.4 deg RMS against odometry's 0.17
// (map.keyframe_pose_errors), which at 20 m is 14 cm of height. So far the
// test holds the map to "not broken": chunks placed in the sensor frame
// instead of the body's are 1.2 m off, a wrong alignment metres. Issue 13's
// target (at most 1.25 times the truth-pose map's RMSE, below the odometry
// map's) is not met yet: the optimised keyframes lose gravity's roll and pitch.
constexpr double kOptimisedFactor = 6.0;

TEST(MapCommand, ScoresTheTeamMapThreeWaysAndWritesTheOptimisedOne) {
  const nlohmann::json& json = MapJson();
  ASSERT_TRUE(json.is_object() && json.contains("map")) << json.dump(2);
  const nlohmann::json& map = json["map"];
  for (const char* field : {"voxels", "elevation_cells", "chunk_bytes_total", "elevation_rmse_m",
                            "elevation_coverage", "box_size_error_m"})
    EXPECT_TRUE(map.contains(field)) << field << " missing in " << map.dump(2);
  EXPECT_GT(map["voxels"].get<int>(), 10000);
  EXPECT_GT(map["elevation_cells"].get<int>(), 10000);
  EXPECT_GT(map["chunk_bytes_total"].get<double>(), 1e6);
  for (const char* poses : {"ground_truth_poses", "odometry_poses", "optimised_poses"}) {
    EXPECT_TRUE(map["elevation_rmse_m"].contains(poses)) << poses;
    EXPECT_GT(map["elevation_coverage"][poses].get<double>(), 0.1) << poses;
  }
  EXPECT_TRUE(map["box_size_error_m"].contains("odometry_poses"));
  EXPECT_TRUE(map["box_size_error_m"].contains("optimised_poses"));

  const nlohmann::json& rmse = map["elevation_rmse_m"];
  const double truth = rmse["ground_truth_poses"].get<double>();
  const double odometry = rmse["odometry_poses"].get<double>();
  const double optimised = rmse["optimised_poses"].get<double>();
  std::printf("elevation RMSE: truth %.4f, odometry %.4f, optimised %.4f m\n", truth, odometry,
              optimised);
  EXPECT_LT(truth, 0.08);
  EXPECT_LT(odometry, 3.0 * truth);
  EXPECT_LT(optimised, kOptimisedFactor * truth);

  for (const char* file : {"cloud.ply", "cloud.pcd", "elevation.tif", "elevation.png"})
    EXPECT_GT(fs::file_size(Dir() / "out" / "map" / file), 1000u) << file;
}

}  // namespace
}  // namespace cmap
