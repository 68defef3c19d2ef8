// The swarm's report: accuracy figures in the table and the JSON, and "-"
// (never 0) for a figure a robot does not have.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "peers/swarm/launcher.h"

namespace cmap::peers {
namespace {

using ::testing::Not;

// A recording run: r0 in the team, r1 without separators (no team ATE).
SwarmResult RecordingResult() {
  SwarmResult result;
  result.scenario = "test";
  RobotReport in_team;
  in_team.name = "r0";
  in_team.from_recording = true;
  in_team.ate_m = 0.5;
  in_team.ate_odometry_m = 2.0;
  in_team.ate_odometry_aligned_m = 1.0;
  in_team.ate_ratio = 0.25;
  in_team.ate_ratio_aligned = 0.5;
  in_team.distance_m = 100.0;
  in_team.drift_odometry_percent = 3.0;
  RobotReport alone = in_team;
  alone.name = "r1";
  alone.robot = 1;
  alone.ate_m.reset();
  alone.ate_ratio.reset();
  alone.ate_ratio_aligned.reset();
  result.robots = {in_team, alone};
  return result;
}

// The whitespace-separated cells of the table row that starts with `name`.
std::vector<std::string> Row(const std::string& table, const std::string& name) {
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream cells(line);
    std::vector<std::string> row;
    for (std::string cell; cells >> cell;) row.push_back(cell);
    if (!row.empty() && row.front() == name) return row;
  }
  return {};
}

TEST(SwarmReport, TableShowsBothOdometryFiguresAndBothRatios) {
  const std::vector<std::string> row = Row(SwarmResultToTable(RecordingResult()), "r0");
  EXPECT_THAT(row, ::testing::IsSupersetOf({"0.5000", "2.000", "1.000", "25%", "50%", "3.00%"}));
}

TEST(SwarmReport, ARobotWithoutTeamAtePrintsADashInEveryTeamCell) {
  const std::string table = SwarmResultToTable(RecordingResult());
  const std::vector<std::string> row = Row(table, "r1");
  ASSERT_FALSE(row.empty()) << table;
  EXPECT_EQ(std::count(row.begin(), row.end(), "-"), 3) << table;  // ATE, ratio, ratio al.
  EXPECT_THAT(row, Not(::testing::Contains("0%"))) << table;
  EXPECT_THAT(row, ::testing::IsSupersetOf({"2.000", "1.000"})) << "its odometry figures stay";
}

TEST(SwarmReport, JsonCarriesBothOdometryFiguresAndRatios) {
  const nlohmann::json j = nlohmann::json::parse(SwarmResultToJson(RecordingResult()));
  const nlohmann::json& r0 = j["robots"][0];
  EXPECT_EQ(r0["ate_odometry_m"], 2.0);
  EXPECT_EQ(r0["ate_odometry_aligned_m"], 1.0);
  EXPECT_EQ(r0["ate_ratio"], 0.25);
  EXPECT_EQ(r0["ate_ratio_aligned"], 0.5);
  const nlohmann::json& r1 = j["robots"][1];
  EXPECT_TRUE(r1["ate_m"].is_null());
  EXPECT_TRUE(r1["ate_ratio"].is_null());
  EXPECT_TRUE(r1["ate_ratio_aligned"].is_null());
  EXPECT_EQ(r1["ate_odometry_aligned_m"], 1.0);
}

// Every detection accounted for: sent, used or skipped with its reason.
TEST(SwarmReport, TableAccountsForEveryDetection) {
  SwarmResult result = RecordingResult();
  for (RobotReport& r : result.robots) r.from_recording = true;
  result.robots[0].sightings = 12;
  result.robots[1].sightings = 3;
  result.robots[0].detections_used = 2;
  result.robots[1].detections_used = 11;
  result.robots[1].detections_skipped = 2;
  result.robots[1].detections_skipped_by_reason = {{"no vertex of the target near the stamp", 2}};
  const std::string table = SwarmResultToTable(result);
  EXPECT_THAT(Row(table, "r1"), ::testing::IsSupersetOf({"3", "11", "2"})) << table;
  EXPECT_NE(table.find("detections: 15 sent as sightings, 13 used as separators, 2 skipped "
                       "(2 no vertex of the target near the stamp)"),
            std::string::npos)
      << table;
  EXPECT_EQ(table.find("no ground truth"), std::string::npos);
}

TEST(SwarmReport, ARecordingWithoutGroundTruthSaysWhatCouldNotBeScored) {
  SwarmResult result = RecordingResult();
  for (RobotReport& r : result.robots) {
    r.from_recording = true;
    r.ate_m.reset();
    r.ate_odometry_m.reset();
    r.ate_odometry_aligned_m.reset();
    r.ate_ratio.reset();
    r.ate_ratio_aligned.reset();
    r.distance_m.reset();
    r.drift_odometry_percent.reset();
  }
  const std::string table = SwarmResultToTable(result);
  EXPECT_NE(table.find("no ground truth: ATE, distance and drift could not be scored"), std::string::npos) << table;
  const std::vector<std::string> row = Row(table, "r0");
  EXPECT_GE(std::count(row.begin(), row.end(), "-"), 7) << table;
}

}  // namespace
}  // namespace cmap::peers
