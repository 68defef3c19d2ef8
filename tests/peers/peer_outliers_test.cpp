// Online loop closures (PeerOutliers in process, then) and the outlier test over DDS: four cmap-peer processes on PCM's spoiled
// four-robot set (each pair's true separators first in the lower robot's
// file, as many random ones after) reject the false separators, keep the
// true ones, and the two robots of every pair list the same rejections,
// each having decided on its own from the odometry chains they exchanged.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "peer_team.h"
#include "outliers/generator_labels.h"
#include "outliers/synthetic_team.h"
#include "peers/peer/peer_outliers.h"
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

// Online, loop closures met after the first epoch pass PCM too. Epoch 1
// holds one false loop closure alone (a clique of one: kept); epoch 2 brings
// eight true ones and two false: the agent gets the eight, the new false
// ones never reach it, and the old one is reported as rejected after
// admission (it stays: an agent cannot lose inner constraints).
TEST(PeerOutliers, OnlineLoopClosuresPassTheConsistencyTestAsTheFirstOnesDo) {
  std::mt19937 rng(5);
  const outliers::testing::Noise noise;
  auto robot = outliers::testing::MakeRobot(0, 80, Pose3::Identity(), noise, rng);
  PoseGraph inner = robot.graph;
  auto add = [&](int i, int j, bool outlier) {
    const PoseConstraint c = outliers::testing::MakeSeparator(robot, i, robot, j, outlier, noise, rng);
    EXPECT_TRUE(inner.AddConstraint(c).ok());
    return inner.constraints().back();
  };
  const PoseConstraint old_false = add(3, 40, true);
  PeerOutlierOptions options;
  options.pcm_probability = 0.99;  // 28 pairs of true ones: at 0.95 one or two fail
  auto filter = PeerOutliers::Create(0, options);
  ASSERT_TRUE(filter.ok()) << filter.status().ToString();
  const PoseGraph held = filter->FilterLoopClosures(inner);
  ASSERT_EQ(held.constraints().size(), inner.constraints().size()) << "a lone loop closure is its own clique";
  std::vector<PoseConstraint> added, truths;
  for (int n = 0; n < 10; ++n) {
    const int i = 5 * n + 2, j = i + 20 + n;
    added.push_back(add(i, j, /*outlier=*/n >= 8));
    if (n < 8) truths.push_back(added.back());
  }
  const std::vector<PoseConstraint> taken = filter->FilterNewLoopClosures(inner, held, added);
  EXPECT_GE(taken.size(), truths.size() - 1);
  for (const PoseConstraint& c : taken) {
    EXPECT_TRUE(std::any_of(truths.begin(), truths.end(), [&](const PoseConstraint& t) { return c.from == t.from && c.to == t.to; }))
        << "a false one passed: " << KeyToString(c.from) << "->" << KeyToString(c.to);
  }
  EXPECT_EQ(filter->loop_closures().tested, 11);
  EXPECT_EQ(filter->loop_closures().kept, static_cast<int>(taken.size()));
  EXPECT_EQ(filter->loop_closures().rejected_after_admission, 1) << KeyToString(old_false.from);
  // With PCM off nothing is tested and everything passes.
  PeerOutlierOptions off;
  off.pcm_enabled = false;
  auto open = PeerOutliers::Create(0, off);
  ASSERT_TRUE(open.ok());
  EXPECT_EQ(open->FilterNewLoopClosures(inner, held, added).size(), added.size());
}

// With PCM off, a separator is admitted once the other robot's chain lists
// the vertex it names there, never before, whoever published it.
TEST(PeerOutliers, WithoutPcmASeparatorWaitsForItsVertexInTheOtherRobotsChain) {
  PeerOutlierOptions off;
  off.pcm_enabled = false;
  auto filter = PeerOutliers::Create(0, off);
  ASSERT_TRUE(filter.ok());
  auto separator = [](int own, int far) {
    PoseConstraint c;
    c.from = MakeKey(2, far);
    c.to = MakeKey(0, own);
    c.information = Matrix6d::Identity();
    c.kind = ConstraintKind::kSeparator;
    return c;
  };
  ASSERT_TRUE(filter->AddCandidate(separator(1, 5)).ok());
  ASSERT_TRUE(filter->AddCandidate(separator(2, 100000)).ok());
  EXPECT_TRUE(filter->Update().admit.empty()) << "no chain of robot 2 yet";
  EXPECT_EQ(filter->num_waiting(), 2);
  OdometryChainSample chain;
  chain.chain.robot = 2;
  for (int i = 0; i < 10; ++i) chain.chain.keys.push_back(MakeKey(2, i));
  filter->TakeChain(chain);
  EXPECT_EQ(filter->num_waiting(), 1) << "before Update: the start-up wait asks then";
  const auto decision = filter->Update();
  ASSERT_EQ(decision.admit.size(), 1u) << "vertex 2:5 is in the chain, 2:100000 is not";
  EXPECT_EQ(decision.admit[0].from, MakeKey(2, 5));
  EXPECT_EQ(filter->num_waiting(), 1);
  EXPECT_TRUE(filter->Update().admit.empty());
}

}  // namespace
}  // namespace cmap::peers
