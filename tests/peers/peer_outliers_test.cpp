// The outlier test over DDS: four cmap-peer processes on PCM's spoiled
// four-robot set (each pair's true separators first in the lower robot's
// file, as many random ones after) reject the false separators, keep the
// true ones, and the two robots of every pair list the same rejections,
// each having decided on its own from the odometry chains they exchanged.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "peer_team.h"
#include "outliers/generator_labels.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

using testing::PeerTeam;
using testing::WaitFor;
using Keys = std::pair<Key, Key>;

using outliers::testing::GeneratorOutliers;

// Each robot's rejected separators, by the pair (lower robot, higher robot).
std::map<std::pair<RobotId, RobotId>, std::set<Keys>> Rejections(PeerTeam& team, const std::vector<RobotSubgraph>& robots,
                                                                  std::map<std::pair<RobotId, RobotId>, std::set<Keys>>* other_view) {
  std::map<std::pair<RobotId, RobotId>, std::set<Keys>> by_lower;
  for (const auto& sub : robots) {
    const nlohmann::json status = team.Status(sub.robot);
    for (const auto& pair : status["outliers"]["pairs"]) {
      const RobotId self = pair["robots"][0], other = pair["robots"][1];
      std::set<Keys> rejected;
      for (const auto& v : pair["rejected"]) rejected.insert({v["from_key"].get<Key>(), v["to_key"].get<Key>()});
      auto& target = self < other ? by_lower : *other_view;
      target[{std::min(self, other), std::max(self, other)}] = std::move(rejected);
    }
  }
  return by_lower;
}

TEST(PeerOutliers, ASpoiledTeamRejectsItsFalseSeparatorsAndEveryPairAgrees) {
  SwarmScenario scenario;
  scenario.g2o_folder = cmap::testing::SharedData(
      "multirobot_outliers_pcm/pairwise_consistency_maximization/spoiled/simulation/example_4robots").string();
  auto data = PrepareTeamData(scenario, "", (testing::BinaryDir() / "test_peers" / "pcm_spoiled_data").string());
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  int separators = 0;
  const std::set<Keys> outliers = GeneratorOutliers(data->team.robots, &separators);
  ASSERT_GT(outliers.size(), 10u);
  PeerTeam team("pcm_spoiled", 181, *data, "outliers: {pcm: {data: true}}\n");
  team.StartAll();
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2, 3}); }, 90.0)) << team.Status(0).dump();

  std::map<std::pair<RobotId, RobotId>, std::set<Keys>> higher;
  const auto lower = Rejections(team, data->team.robots, &higher);
  EXPECT_EQ(lower, higher) << "the two robots of a pair must reject the same separators";
  int outliers_rejected = 0, inliers_rejected = 0;
  for (const auto& [pair, rejected] : lower) {
    for (const Keys& k : rejected) (outliers.count(k) ? outliers_rejected : inliers_rejected)++;
  }
  const int inliers = separators - static_cast<int>(outliers.size());
  EXPECT_GE(outliers_rejected, 0.95 * static_cast<double>(outliers.size()));
  EXPECT_LE(inliers_rejected, 0.05 * inliers);
  const SwarmResult result = team.Evaluate();
  EXPECT_LE(result.relative_gap, 1e-4) << result.message;
  EXPECT_GE(result.relative_gap, -1e-9) << result.message;
  for (const auto& sub : data->team.robots) {
    EXPECT_EQ(team.Status(sub.robot)["outliers"]["waiting_for_chains"], 0) << sub.robot;
    EXPECT_EQ(team.Stop(sub.robot), 0) << sub.robot;
  }
}

}  // namespace
}  // namespace cmap::peers
