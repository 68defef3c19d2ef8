#include "consensus/coarse.h"

#include <gtest/gtest.h>

#include <random>

#include "graph/chi2.h"
#include "io/g2o_io.h"
#include "consensus/partition.h"
#include "test_paths.h"

namespace cmap::consensus {
namespace {

Pose3 RandomPose(std::mt19937& rng, double spread_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng);
  xi.head<3>() *= spread_m;
  return ExpSE3(xi);
}

// Central differences of the error under T <- Exp(xi) T, xi applied to the
// `to` robot (+) and the `from` robot (-), against CoarseJacobian.
void ExpectJacobianMatchesNumeric(const PoseConstraint& c, const Pose3& Ti, const Pose3& Tj) {
  const Matrix6d J = CoarseJacobian(c, Ti, Tj);
  constexpr double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    const Vector6d d = h * Vector6d::Unit(k);
    const Vector6d to_plus = ConstraintError(c, Ti, ExpSE3(d) * Tj);
    const Vector6d to_minus = ConstraintError(c, Ti, ExpSE3(-d) * Tj);
    const Vector6d numeric_to = (to_plus - to_minus) / (2 * h);
    EXPECT_LT((numeric_to - J.col(k)).norm(), 1e-6 * std::max(1.0, J.col(k).norm()))
        << "column " << k << "\nnumeric " << numeric_to.transpose() << "\nanalytic "
        << J.col(k).transpose();
    if (c.from == kEnuBaseKey) continue;
    const Vector6d from_plus = ConstraintError(c, ExpSE3(d) * Ti, Tj);
    const Vector6d from_minus = ConstraintError(c, ExpSE3(-d) * Ti, Tj);
    const Vector6d numeric_from = (from_plus - from_minus) / (2 * h);
    EXPECT_LT((numeric_from + J.col(k)).norm(), 1e-6 * std::max(1.0, J.col(k).norm()))
        << "from column " << k;
  }
}

TEST(Coarse, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    PoseConstraint c;
    c.from = MakeKey(0, 1);
    c.to = MakeKey(1, 2);
    const Pose3 Ti = RandomPose(rng, 20.0), Tj = RandomPose(rng, 20.0);
    // Near the optimum (small error) and far from it, where g2o flips the
    // quaternion sign in about half the trials.
    const Pose3 noise = trial % 2 ? RandomPose(rng, 1.0) : ExpSE3(0.01 * LogSE3(RandomPose(rng, 1.0)));
    c.T_from_to = (Ti.Inverse() * Tj) * noise;
    ExpectJacobianMatchesNumeric(c, Ti, Tj);
  }
}

TEST(Coarse, JacobianOfAnAbsoluteConstraintMatchesCentralDifferences) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    PoseConstraint c;
    c.from = kEnuBaseKey;
    c.to = MakeKey(0, 3);
    c.kind = ConstraintKind::kAbsolute;
    const Pose3 Tj = RandomPose(rng, 20.0);
    c.T_from_to = Tj * RandomPose(rng, 0.5);
    ExpectJacobianMatchesNumeric(c, Pose3::Identity(), Tj);
  }
}

TEST(Coarse, RobustWeightIsTheDerivativeOfTheLoss) {
  RobustLoss huber{RobustLoss::Type::kHuber, 2.0}, cauchy{RobustLoss::Type::kCauchy, 2.0};
  EXPECT_DOUBLE_EQ(RobustWeight(RobustLoss{}, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(RobustWeight(huber, 3.0), 1.0);
  EXPECT_NEAR(RobustWeight(huber, 16.0), 0.5, 1e-15);  // rho = 2 b sqrt(s) - b^2
  EXPECT_NEAR(RobustWeight(cauchy, 4.0), 0.5, 1e-15);  // rho = c^2 log(1 + s / c^2)
}

// The team at its optimum with one robot moved rigidly: the coarse step
// (iterated, since the motion is large) must put it back, because only
// rigid motions separate the perturbed team from the optimum.
TEST(Coarse, UndoesARigidMotionOfOneRobot) {
  auto grid = ReadG2o(testing::SharedData("pgo3d_benchmarks/smallGrid3D.g2o").string());
  ASSERT_TRUE(grid.ok());
  PoseGraph optimum = grid->graph;
  ASSERT_TRUE(SolvePoseGraph(SolverOptions{}, &optimum).ok());
  auto team = *SplitContiguous(optimum, 3);
  std::map<RobotId, std::map<Key, Pose3>> poses;
  for (const auto& sub : team) poses[sub.robot] = sub.inner.poses();
  const auto reference = poses;
  const Pose3 motion = ExpSE3((Vector6d() << 0.5, -0.3, 0.2, 0.05, -0.04, 0.03).finished());
  for (auto& [key, pose] : poses[1]) pose = motion * pose;

  const std::set<RobotId> live{0, 1, 2};
  for (int iteration = 0; iteration < 5; ++iteration) {
    std::map<RobotId, CoarseContribution> shares;
    for (const auto& sub : team) {
      std::map<Key, Pose3> neighbours;
      for (const auto& [r, p] : poses)
        if (r != sub.robot) neighbours.insert(p.begin(), p.end());
      std::set<Key> fixed;
      if (sub.robot == 0) fixed.insert(poses[0].begin()->first);
      shares[sub.robot] = ComputeCoarseContribution(sub, fixed, 0, SolverOptions{}, poses[sub.robot],
                                                    neighbours);
    }
    auto delta = SolveCoarse(shares, live);
    ASSERT_TRUE(delta.ok()) << delta.status().ToString();
    EXPECT_FALSE(delta->count(MakeKey(0, 0))) << "the pinned robot moved";
    EXPECT_EQ(delta->size(), 2u);
    for (auto& [r, p] : poses) ApplyCoarseCorrection(*delta, 0, &p);
  }
  double worst = 0.0;
  for (const auto& [r, p] : poses)
    for (const auto& [key, pose] : p) worst = std::max(worst, TranslationDistance(pose, reference.at(r).at(key)));
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace cmap::consensus
