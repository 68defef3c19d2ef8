// `cmap map` end to end on a short simulated recording: the team map placed
// three ways, scored, and written (peers/cmap/map_command.cpp, team_map.cpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;

using cmap::testing::CmapBinary;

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

// This process's folder, removed when it ends.
const fs::path& Dir() {
  static const cmap::testing::ScratchDir dir("cmap_map_command_test");
  return dir.path();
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

// Issue 13's target: the optimised map's elevation RMSE at most 1.25 times
// the ground-truth-pose map's, which this recording (deterministic, the
// shipped configs) meets with attitude priors and misses by a factor of
// several without them (the optimised keyframes tilt). Forty seconds are
// too short for odometry to drift much, so the "below odometry" half of the
// target is measured on the full run (docs/BENCHMARKS.md), not here.
constexpr double kOptimisedFactor = 1.25;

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

  for (const char* file : {"cloud.ply", "cloud.pcd", "elevation.tif", "elevation.png",
                           "elevation_odometry.tif", "elevation_odometry.png"})
    EXPECT_GT(fs::file_size(Dir() / "out" / "map" / file), 1000u) << file;
}

// `cmap swarm --json` on the same recording: the peers over DDS (a domain
// of its own), then the team map at their estimates, scored and written to
// OUT/map/ as `cmap map` does it. Same chunks and options, estimates that
// agree to the consensus tolerance: the same figures to within a few %.
TEST(SwarmCommand, ScoresTheTeamMapAtThePeersEstimates) {
  const nlohmann::json& reference = MapJson();
  ASSERT_TRUE(reference.contains("map"));
  const std::string command =
      CmapBinary().string() + " swarm --scenario " +
      (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string() + " --data " +
      (Dir() / "data").string() + " --domain 159 --timeout 120 --json --out " + (Dir() / "swarm").string();
  const nlohmann::json json = nlohmann::json::parse(RunCommand(command), nullptr, false);
  ASSERT_TRUE(json.is_object() && json.contains("map")) << json.dump(2);
  EXPECT_TRUE(json.value("converged", false)) << json.value("message", "") << "\n" << json["robots"].dump(2);
  const nlohmann::json& map = json["map"];
  std::uint64_t chunk_bytes = 0;
  for (const auto& r : json["robots"]) chunk_bytes += r["chunk_bytes_sent"].get<std::uint64_t>();
  EXPECT_EQ(map["chunk_bytes_total"].get<std::uint64_t>(), chunk_bytes);
  EXPECT_NEAR(map["voxels"].get<double>(), reference["map"]["voxels"].get<double>(),
              0.02 * reference["map"]["voxels"].get<double>());
  for (const char* poses : {"ground_truth_poses", "odometry_poses", "optimised_poses"}) {
    const double expected = reference["map"]["elevation_rmse_m"][poses].get<double>();
    EXPECT_NEAR(map["elevation_rmse_m"][poses].get<double>(), expected, 0.05 * expected + 0.002) << poses;
  }
  for (const char* file : {"cloud.ply", "elevation.tif", "elevation_odometry.tif"})
    EXPECT_TRUE(fs::exists(Dir() / "swarm" / "map" / file)) << file;
}

}  // namespace
}  // namespace cmap
