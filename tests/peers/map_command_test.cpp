// `cmap map` end to end on a shortened lunar_team (the demo scenario): the
// README's headline claim, every rover's ATE well under its odometry's, at a
// scale the suite can afford. It runs build/bin/cmap as a user does and
// reads its JSON, so it checks the path the claim is measured on: front
// ends, two consensus rounds with team matching between them, evaluation.
// And a recording without ground truth, through `cmap map` and through
// `cmap swarm` over DDS: it maps and optimises, and nothing is scored.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cmap_command.h"
#include "peers/swarm/process.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

// The claim at 48 s instead of 300 s (the first moment REU-2 has met
// REU-3, so every rover is in the team's frame): about 29 s on one core
// (simulation 17 s, cmap map 13 s). Measured, ATE against odometry's
// (dead reckoning from the true start): REU-1 0.074 / 0.390 m (0.19), REU-2
// 0.127 / 0.426 (0.30), REU-3 0.142 / 0.506 (0.28); relative gap 1.7e-5.
// At full length the README quotes 6-11 %; 0.5 leaves room for the
// shorter run while still failing a team that barely beats dead reckoning.
TEST(MapCommand, EveryRoverEndsWellUnderItsOdometryAteOnAShortLunarTeam) {
  const cmap::testing::ScratchDir scratch("cmap_map_command");
  const fs::path data = SimulateLunarTeam(scratch.path() / "dataset", 48.0);
  const nlohmann::json j = RunCmapMap(data, scratch.path() / "map.log");
  ASSERT_TRUE(j.is_object());
  SCOPED_TRACE(j["final"].dump(2));
  EXPECT_LE(j.value("relative_gap", 1.0), 1e-4) << "the team short of the centralised optimum";
  const nlohmann::json& robots = j["final"]["robots"];
  ASSERT_EQ(robots.size(), 3u);
  for (const auto& r : robots) {
    const std::string name = r.value("name", "");
    ASSERT_FALSE(r["ate_m"].is_null()) << name << " is not in the team's frame";
    const double ate = r["ate_m"], odometry = r["ate_odometry_m"];
    EXPECT_LT(ate, 0.5 * odometry)
        << name << ": ATE " << ate << " m, odometry " << odometry << " m";
  }
}

// A recording without ground truth (issue 14) still maps and optimises,
// writes its estimates and map, and its report says nothing could be scored.
TEST(MapCommand, ARecordingWithoutGroundTruthMapsAndItsReportSaysNothingWasScored) {
  const cmap::testing::ScratchDir scratch("cmap_map_nogt");
  const fs::path data = SimulateLunarTeam(scratch.path() / "data", 20.0, /*groundtruth=*/false);
  ASSERT_FALSE(fs::exists(data / "reu1" / "groundtruth.tum"));
  const fs::path out = scratch.path() / "run";
  const nlohmann::json j = RunCmapMap(data, scratch.path() / "map.log", out);
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j["final"]["robots"].is_string()) << j["final"].dump();
  EXPECT_EQ(j["map"]["scored"], false);
  EXPECT_GT(j["map"]["voxels"].get<int>(), 1000);
  for (const char* robot : {"reu1", "reu2", "reu3"}) EXPECT_TRUE(fs::exists(out / robot / "estimate.tum")) << robot;
  EXPECT_TRUE(fs::exists(out / "map" / "elevation.tif"));
  const fs::path log = scratch.path() / "report.log";
  auto report = ChildProcess::Spawn({(testing::BinaryDir() / "bin" / "cmap").string(), "report", "--run", out.string()},
                                    log.string());
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  if (!testing::WaitFor([&] { return !report->Running(); }, 120.0)) report->Stop(1.0);
  ASSERT_EQ(report->ExitStatus(), 0) << "see " << log;
  std::ifstream page(out / "report" / "index.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Nothing could be scored: the recording has no ground truth"), std::string::npos);
}

// The same over DDS: `cmap swarm` on a recording without ground truth runs
// the team to convergence and writes every robot's estimate; nothing is
// scored, and nothing pretends to be.
TEST(SwarmCommand, ARecordingWithoutGroundTruthConvergesOverDdsAndScoresNothing) {
  const cmap::testing::ScratchDir scratch("cmap_swarm_nogt");
  const fs::path data = SimulateLunarTeam(scratch.path() / "data", 20.0, /*groundtruth=*/false);
  const fs::path out = scratch.path() / "run";
  const nlohmann::json j = RunCmapJson(
      {"swarm", "--scenario", (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string(), "--data",
       data.string(), "--domain", "230", "--timeout", "120", "--json", "--out", out.string()},
      scratch.path() / "swarm.log");
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j.value("converged", false)) << j.value("message", "");
  EXPECT_LE(j.value("relative_gap", 1.0), 1e-4);
  ASSERT_EQ(j["robots"].size(), 3u) << j.dump(2);
  for (const auto& r : j["robots"]) {
    const std::string name = r.value("name", "");
    EXPECT_TRUE(!r.contains("ate_m") || r["ate_m"].is_null()) << name << ": " << r.dump();
    EXPECT_TRUE(!r.contains("ate_odometry_m") || r["ate_odometry_m"].is_null()) << name;
    EXPECT_TRUE(fs::exists(out / name / "estimate.tum")) << name;
  }
  ASSERT_TRUE(j.contains("map")) << j.dump(2);
  EXPECT_EQ(j["map"].value("scored", true), false) << j["map"].dump(2);
}

}  // namespace
}  // namespace cmap::peers
