#include "consensus/local_problem.h"

#include <gtest/gtest.h>

#include <random>

#include "consensus/team.h"
#include "geometry/so3.h"
#include "graph/chi2.h"
#include "io/g2o_io.h"
#include "random_poses.h"
#include "test_paths.h"

namespace cmap::consensus {
namespace {

using ::cmap::testing::RandomPose;

PoseConstraint Measured(Key from, Key to, const std::map<Key, Pose3>& truth) {
  PoseConstraint c;
  c.from = from;
  c.to = to;
  c.T_from_to = truth.at(from).Inverse() * truth.at(to);
  c.information = Matrix6d::Identity() * 10.0;
  return c;
}

// Robot 1 owns five vertices (a chain and one loop), robot 2 three; three
// separators join them. Every measurement is exact, so the truth is each
// stage's exact solution once the neighbours' values are the truth.
struct TwoRobots {
  std::map<Key, Pose3> truth;
  RobotSubgraph robot1;
  std::map<Key, Pose3> neighbours;  // robot 2's vertices at the truth

  TwoRobots() {
    std::mt19937 rng(5);
    for (std::uint64_t i = 0; i < 5; ++i) truth[MakeKey(1, i)] = RandomPose(rng, 3.0);
    for (std::uint64_t i = 0; i < 3; ++i) truth[MakeKey(2, i)] = RandomPose(rng, 3.0);
    robot1.robot = 1;
    for (std::uint64_t i = 0; i < 5; ++i)
      EXPECT_TRUE(robot1.inner.AddPose(MakeKey(1, i), Pose3()).ok());
    for (std::uint64_t i = 0; i + 1 < 5; ++i)
      EXPECT_TRUE(
          robot1.inner.AddConstraint(Measured(MakeKey(1, i), MakeKey(1, i + 1), truth)).ok());
    EXPECT_TRUE(robot1.inner.AddConstraint(Measured(MakeKey(1, 4), MakeKey(1, 1), truth)).ok());
    robot1.separators = {Measured(MakeKey(1, 0), MakeKey(2, 0), truth),
                         Measured(MakeKey(2, 1), MakeKey(1, 3), truth),
                         Measured(MakeKey(1, 4), MakeKey(2, 2), truth)};
    for (std::uint64_t i = 0; i < 3; ++i) neighbours[MakeKey(2, i)] = truth.at(MakeKey(2, i));
  }
  std::map<Key, Eigen::Matrix3d> Rotations(const std::map<Key, Pose3>& poses) const {
    std::map<Key, Eigen::Matrix3d> out;
    for (const auto& [key, pose] : poses) out[key] = pose.R();
    return out;
  }
  std::map<Key, Eigen::Matrix3d> IdentityRotations() const {
    std::map<Key, Eigen::Matrix3d> out;
    for (const auto& [key, pose] : robot1.inner.poses()) out[key] = Eigen::Matrix3d::Identity();
    return out;
  }
};

TEST(LocalProblem, StageOneRecoversTheTrueRotationsFromExactMeasurements) {
  const TwoRobots t;
  auto R = SolveLocalRotations(t.robot1, {}, ChordalWeights::kInformation, t.IdentityRotations(),
                               t.Rotations(t.neighbours));
  ASSERT_TRUE(R.ok()) << R.status().ToString();
  ASSERT_EQ(R->size(), 5u);
  for (const auto& [key, M] : *R) {
    // The relaxation's exact solution is the truth; only the 1e-9 pull
    // toward the current value (identity) moves it.
    EXPECT_LT((M - t.truth.at(key).R()).norm(), 1e-7) << KeyToString(key);
  }
}

// A fixed vertex keeps `current` exactly; separators to neighbours not in
// the map are left out, so the inner loop alone, from the anchored vertex,
// still gives the truth.
TEST(LocalProblem, StageOneKeepsFixedVerticesAndIgnoresUnknownNeighbours) {
  const TwoRobots t;
  LocalAnchors anchors;
  anchors.fixed = {MakeKey(1, 2)};
  auto current = t.IdentityRotations();
  current[MakeKey(1, 2)] = t.truth.at(MakeKey(1, 2)).R();
  auto R = SolveLocalRotations(t.robot1, anchors, ChordalWeights::kUnit, current, {});
  ASSERT_TRUE(R.ok()) << R.status().ToString();
  EXPECT_EQ(R->at(MakeKey(1, 2)), current.at(MakeKey(1, 2)));
  for (const auto& [key, M] : *R)
    EXPECT_LT((M - t.truth.at(key).R()).norm(), 1e-7) << KeyToString(key);
}

// Degenerate: a vertex that nothing ties to anything known (here: no
// anchor, no neighbour, and an extra vertex without constraints) keeps its
// current value instead of making the system singular.
TEST(LocalProblem, AVertexTiedToNothingKnownKeepsItsCurrentValue) {
  TwoRobots t;
  const Key lonely = MakeKey(1, 9);
  ASSERT_TRUE(t.robot1.inner.AddPose(lonely, Pose3()).ok());
  auto current = t.IdentityRotations();
  current[lonely] = ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.3));
  auto R = SolveLocalRotations(t.robot1, {}, ChordalWeights::kInformation, current, {});
  ASSERT_TRUE(R.ok()) << R.status().ToString();
  EXPECT_LT((R->at(lonely) - current.at(lonely)).norm(), 1e-12);

  auto R_star = t.Rotations(t.truth);
  R_star[lonely] = current.at(lonely);
  auto d = SolveLocalPoseUpdates(t.robot1, {}, ChordalWeights::kInformation, R_star, {}, {});
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_LT(d->at(lonely).norm(), 1e-12) << "the update starts from zero";

  RobotSubgraph empty;
  empty.robot = 4;
  EXPECT_TRUE(SolveLocalRotations(empty, {}, ChordalWeights::kUnit, {}, {})->empty());
  EXPECT_TRUE(SolveLocalPoseUpdates(empty, {}, ChordalWeights::kUnit, {}, {}, {})->empty());
  EXPECT_EQ(LocalCost(empty, {}, {}), 0.0);
}

TEST(LocalProblem, RetractUpdateRotatesOnTheRightAndSetsTheTranslation) {
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0, 0, 0.3));
  Vector6d update;
  update << 1, 2, 3, 0, 0, 0.2;
  const Pose3 T = RetractUpdate(R, update);
  EXPECT_LT((T.translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_LT((T.R() - ExpSO3(Eigen::Vector3d(0, 0, 0.5))).norm(), 1e-12);
}

// At the true rotations, with the neighbours' corrections at their true
// translations, the linear pose step lands on the true poses.
TEST(LocalProblem, StageTwoAtTheTrueRotationsGivesTheTruePoses) {
  const TwoRobots t;
  std::map<Key, Vector6d> neighbour_updates;
  for (const auto& [key, pose] : t.neighbours) {
    neighbour_updates[key] = Vector6d::Zero();
    neighbour_updates[key].head<3>() = pose.translation;
  }
  LocalAnchors anchors;
  anchors.fixed = {MakeKey(1, 0)};
  const std::map<Key, Pose3> fixed_poses = {{MakeKey(1, 0), t.truth.at(MakeKey(1, 0))}};
  for (const auto& [name, a] :
       {std::pair{"free", LocalAnchors{}}, std::pair{"anchored", anchors}}) {
    SCOPED_TRACE(name);
    auto d = SolveLocalPoseUpdates(t.robot1, a, ChordalWeights::kInformation, t.Rotations(t.truth),
                                   fixed_poses, neighbour_updates);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    for (const auto& [key, update] : *d) {
      const Pose3 T = RetractUpdate(t.truth.at(key).R(), update);
      EXPECT_LT(TranslationDistance(T, t.truth.at(key)), 1e-7) << KeyToString(key);
      EXPECT_LT(RotationAngle(T, t.truth.at(key)), 1e-7) << KeyToString(key);
    }
    if (!a.fixed.empty()) {
      const Vector6d& fixed = d->at(MakeKey(1, 0));
      EXPECT_EQ(Eigen::Vector3d(fixed.head<3>()), t.truth.at(MakeKey(1, 0)).translation);
      EXPECT_EQ(Eigen::Vector3d(fixed.tail<3>()), Eigen::Vector3d::Zero());
    }
  }
}

// From poses 0.3 m and 0.1 rad off, with neighbours at the truth, the local
// nonlinear solve returns the truth and reports how far it moved.
TEST(LocalProblem, StageThreeConvergesToTheTruthWithNeighboursFixed) {
  const TwoRobots t;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::map<Key, Pose3> current;
  for (const auto& [key, pose] : t.robot1.inner.poses()) {
    Vector6d xi;
    for (int i = 0; i < 6; ++i) xi(i) = u(rng) * (i < 3 ? 0.3 : 0.1);
    current[key] = t.truth.at(key) * ExpSE3(xi);
  }
  auto result = SolveLocalRefinement(t.robot1, {}, SolverOptions{}, current, t.neighbours);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_GT(result->iterations, 0);
  double max_step = 0.0;
  for (const auto& [key, pose] : result->poses) {
    EXPECT_LT(TranslationDistance(pose, t.truth.at(key)), 1e-6) << KeyToString(key);
    EXPECT_LT(RotationAngle(pose, t.truth.at(key)), 1e-6) << KeyToString(key);
    max_step = std::max(max_step, TranslationDistance(pose, current.at(key)));
  }
  EXPECT_NEAR(result->max_step_m, max_step, 1e-12);
  EXPECT_FALSE(result->poses.count(MakeKey(2, 0))) << "neighbours are not returned";
}

// Hand-computed: an inner edge 1 m off (information I) costs 1; a separator
// 2 m off costs half of 4, and nothing while its neighbour is unknown.
TEST(LocalProblem, LocalCostCountsHalfOfEachSeparatorWithAKnownNeighbour) {
  RobotSubgraph p;
  p.robot = 1;
  const Key a = MakeKey(1, 0), b = MakeKey(1, 1), n = MakeKey(2, 0);
  ASSERT_TRUE(p.inner.AddPose(a, Pose3()).ok());
  ASSERT_TRUE(p.inner.AddPose(b, Pose3()).ok());
  PoseConstraint inner;
  inner.from = a;
  inner.to = b;
  ASSERT_TRUE(p.inner.AddConstraint(inner).ok());
  PoseConstraint separator = inner;
  separator.to = n;
  p.separators = {separator};
  const std::map<Key, Pose3> own = {
      {a, Pose3()}, {b, Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0))}};
  const std::map<Key, Pose3> neighbour = {
      {n, Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 2, 0))}};
  EXPECT_NEAR(LocalCost(p, own, neighbour), 1.0 + 0.5 * 4.0, 1e-12);
  EXPECT_NEAR(LocalCost(p, own, {}), 1.0, 1e-12);
  // distributed-mapper's chordal cost: 1/2 ||t_j - t_i - R_i t_ij||^2, a quarter for the separator.
  EXPECT_NEAR(LocalChordalCost(p, own, neighbour), 0.5 * 1.0 + 0.25 * 4.0, 1e-12);
}

// Summed over the agents each separator counts once: the team's local costs
// add up to the merged graph's chi2 and chordal cost.
TEST(LocalProblem, LocalCostsOfTheAgentsSumToTheTeamCost) {
  auto team = ReadMultiRobotFolder(
      testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots").string());
  ASSERT_TRUE(team.ok()) << team.status().ToString();
  const PoseGraph merged = *MergeTeam(team->robots);
  double chi2 = 0.0, chordal = 0.0;
  for (const RobotSubgraph& sub : team->robots) {
    std::map<Key, Pose3> neighbours;
    for (const auto& c : sub.separators) {
      const Key far = sub.inner.HasPose(c.from) ? c.to : c.from;
      neighbours[far] = merged.pose(far);
    }
    chi2 += LocalCost(sub, sub.inner.poses(), neighbours);
    chordal += LocalChordalCost(sub, sub.inner.poses(), neighbours);
  }
  const double expected_chi2 = GraphChi2(merged), expected_chordal = ChordalCost(merged);
  ASSERT_GT(expected_chi2, 0.0);
  EXPECT_NEAR(chi2, expected_chi2, 1e-9 * expected_chi2);
  EXPECT_NEAR(chordal, expected_chordal, 1e-9 * expected_chordal);
}

}  // namespace
}  // namespace cmap::consensus
