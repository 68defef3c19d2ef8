#include "outliers/team_pcm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "io/g2o_io.h"
#include "outliers/synthetic_team.h"
#include "outliers/generator_labels.h"
#include "test_paths.h"

namespace cmap::outliers {
namespace {

using Keys = std::pair<Key, Key>;

using testing::GeneratorOutliers;

TEST(FilterTeam, SpoiledTwoRobotSetMeetsTheTargets) {
  const auto dir = cmap::testing::SharedData(
      "multirobot_outliers_pcm/pairwise_consistency_maximization/spoiled/simulation/example_2robots");
  ASSERT_TRUE(std::filesystem::exists(dir)) << dir;
  G2oReadOptions read;
  read.skip_unknown_lines = true;  // its 1.g2o carries a truncated line 16
  auto folder = ReadMultiRobotFolder(dir.string(), read);
  ASSERT_TRUE(folder.ok()) << folder.status().ToString();
  EXPECT_EQ(folder->skipped_lines, 1);
  std::vector<RobotSubgraph> team = folder->robots;
  const std::set<Keys> outliers = GeneratorOutliers(team);
  ASSERT_EQ(outliers.size(), 10u);
  auto report = FilterTeam(TeamPcmOptions{}, &team);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->separators, 20);
  ASSERT_EQ(report->separator_pairs.size(), 1u);
  int outliers_rejected = 0, inliers_rejected = 0;
  for (const auto& v : report->rejected_separators) {
    (outliers.count({v.measurement.from, v.measurement.to}) ? outliers_rejected : inliers_rejected)++;
  }
  EXPECT_GE(outliers_rejected, 10 * 0.95);
  EXPECT_LE(inliers_rejected, 10 * 0.05);
  // Both robots' copies of a rejected separator are gone.
  for (const auto& sub : team)
    for (const auto& c : sub.separators) EXPECT_EQ(outliers.count({c.from, c.to}), 0u);
}

TEST(FilterTeam, RejectsLoopClosureOutliersAndLeavesTheRestOfTheGraph) {
  std::mt19937 rng(21);
  const testing::Noise noise;
  auto robot = testing::MakeRobot(0, 40, Pose3::Identity(), noise, rng);
  auto outlier = testing::MakeSeparator(robot, 5, robot, 30, /*outlier=*/true, noise, rng);
  for (int n = 0; n < 6; ++n)
    ASSERT_TRUE(robot.graph.AddConstraint(testing::MakeSeparator(robot, 2 + 5 * n, robot, 9 + 5 * n, false, noise, rng)).ok());
  ASSERT_TRUE(robot.graph.AddConstraint(outlier).ok());
  std::vector<RobotSubgraph> team(1);
  team[0].inner = robot.graph;
  TeamPcmOptions options;
  options.pcm.probability = 0.99;  // six inliers: 15 pairs, each failing 1 % of the time
  auto report = FilterTeam(options, &team);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->loop_closures_total, 7);
  // The outlier goes; at p = 0.99 a true pair fails ~1 % of the time (this
  // seed has such a pair), which may cost the clique one inlier.
  const auto& rejected = report->rejected_loop_closures;
  ASSERT_GE(rejected.size(), 1u);
  ASSERT_LE(rejected.size(), 2u);
  EXPECT_TRUE(std::any_of(rejected.begin(), rejected.end(), [&](const MeasurementVerdict& v) {
    return v.measurement.from == outlier.from && v.measurement.to == outlier.to &&
           v.verdict == Verdict::kInconsistent && v.consistent_with == 0;
  }));
  EXPECT_EQ(team[0].inner.num_constraints(), robot.graph.num_constraints() - static_cast<int>(rejected.size()));
  EXPECT_EQ(team[0].inner.num_poses(), robot.graph.num_poses());
}

// Upstream files round the two robots' copies of a separator differently in
// the last digit: one measurement, tested once, removed from both lists.
TEST(FilterTeam, CopiesThatDifferByRoundingAreOneSeparator) {
  std::mt19937 rng(31);
  const testing::Noise noise;
  auto a = testing::MakeRobot(0, 20, Pose3::Identity(), noise, rng);
  auto b = testing::MakeRobot(1, 20, testing::RandomPose(rng, 3.0), noise, rng);
  std::vector<RobotSubgraph> team(2);
  team[0].robot = 0;
  team[0].inner = a.graph;
  team[1].robot = 1;
  team[1].inner = b.graph;
  for (int n = 0; n < 6; ++n) {
    const auto c = testing::MakeSeparator(a, 3 * n, b, 19 - 3 * n, /*outlier=*/n == 5, noise, rng);
    team[0].separators.push_back(c);
    auto copy = c;
    copy.T_from_to.rotation.x() += 1e-8;
    copy.T_from_to.rotation.normalize();
    team[1].separators.push_back(copy);
  }
  TeamPcmOptions options;
  options.pcm.probability = 0.99;
  auto report = FilterTeam(options, &team);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->separators, 6);
  ASSERT_EQ(report->rejected_separators.size(), 1u);
  EXPECT_EQ(report->rejected_separators[0].measurement.from, MakeKey(0, 15));
  EXPECT_EQ(team[0].separators.size(), 5u);
  EXPECT_EQ(team[1].separators.size(), 5u);
}

}  // namespace
}  // namespace cmap::outliers
