#include "report/run_summary.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/trajectory_io.h"

namespace cmap::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TempFile(const std::string& name) {
  return fs::temp_directory_path() / ("cmap_run_summary_test_" + std::to_string(::getpid()) + "_" + name);
}

RunSummary Example() {
  return {"swarm",
          "/data/lunar_team",
          {{"reu1", 0, "reu1/estimate.tum", 0.5, true, 12, 3, 123456},
           {"reu2", 1, "reu2/estimate.tum", 0.5, false, 0, 0, std::nullopt}}};
}

TEST(RunSummary, RoundTripsEveryField) {
  const fs::path path = TempFile("round_trip.json");
  ASSERT_TRUE(WriteRunSummary(path.string(), Example()).ok());
  auto read = ReadRunSummary(path.string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->command, "swarm");
  EXPECT_EQ(read->dataset, "/data/lunar_team");
  ASSERT_EQ(read->robots.size(), 2u);
  const RobotRunSummary& a = read->robots[0];
  EXPECT_EQ(a.name, "reu1");
  EXPECT_EQ(a.robot, 0);
  EXPECT_EQ(a.estimate_tum, "reu1/estimate.tum");
  EXPECT_DOUBLE_EQ(a.keyframe_period_s, 0.5);
  EXPECT_TRUE(a.in_team);
  EXPECT_EQ(a.separators, 12);
  EXPECT_EQ(a.loop_closures, 3);
  ASSERT_TRUE(a.bytes_sent.has_value());
  EXPECT_EQ(*a.bytes_sent, 123456u);
  EXPECT_FALSE(read->robots[1].in_team);
  EXPECT_FALSE(read->robots[1].bytes_sent.has_value());
  fs::remove(path);
}

TEST(RunSummary, AMissingFileSaysWhichCommandsWriteIt) {
  auto read = ReadRunSummary(TempFile("absent.json").string());
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("cmap swarm --out"));
}

// Each malformed file is rejected with a message naming what is wrong.
TEST(RunSummary, RejectsMalformedFilesNamingTheField) {
  const std::pair<std::string, std::string> cases[] = {
      {"not json", "not JSON"},
      {R"({"format": "other", "version": 1})", "format 'other'"},
      {R"({"format": "cmap-run-summary", "version": 2})", "version 2"},
      {R"({"format": "cmap-run-summary", "version": 1, "command": "map", "dataset": ""})", "'robots'"},
      {R"({"format": "cmap-run-summary", "version": 1, "command": "map", "dataset": "", "robots": [
          {"name": "a", "robot": 0, "estimate_tum": "../a.tum", "keyframe_period_s": 1, "in_team": true,
           "separators": 0, "loop_closures": 0}]})", "relative to the run folder"},
      {R"({"format": "cmap-run-summary", "version": 1, "command": "map", "dataset": "", "robots": [
          {"name": "a", "robot": 0, "estimate_tum": "a.tum", "keyframe_period_s": 0, "in_team": true,
           "separators": 0, "loop_closures": 0}]})", "keyframe_period_s must be positive"},
      {R"({"format": "cmap-run-summary", "version": 1, "command": "map", "dataset": "", "robots": [
          {"name": "a", "robot": "zero", "estimate_tum": "a.tum", "keyframe_period_s": 1, "in_team": true,
           "separators": 0, "loop_closures": 0}]})", "'robot' has the wrong type"},
      {R"({"format": "cmap-run-summary", "version": 1, "command": "map", "dataset": "", "robots": [
          {"name": "a", "robot": 0, "keyframe_period_s": 1, "in_team": true,
           "separators": 0, "loop_closures": 0}]})", "'estimate_tum' is missing"},
  };
  const fs::path path = TempFile("bad.json");
  for (const auto& [text, expected] : cases) {
    ASSERT_TRUE(WriteFileAtomically(path.string(), text).ok());
    auto read = ReadRunSummary(path.string());
    ASSERT_FALSE(read.ok()) << text;
    EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_THAT(read.status().message(), HasSubstr(expected)) << text;
  }
  fs::remove(path);
}

}  // namespace
}  // namespace cmap::report
