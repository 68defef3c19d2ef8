#include "consensus/coarse.h"

#include <gtest/gtest.h>

#include <random>

#include "graph/chi2.h"
#include "io/g2o_io.h"
#include "consensus/partition.h"
#include "random_poses.h"
#include "test_paths.h"

namespace cmap::consensus {
namespace {

using ::cmap::testing::RandomPose;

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

// The team at its optimum with one robot moved rigidly: the coarse step
// (iterated, since the motion is large) must put it back, because only
// rigid motions separate the perturbed team from the optimum.
// smallGrid3D at its optimum, split into three robots, with every pose
// moved by `T_world_grid` (the optimum of the moved graph is the moved optimum).
std::vector<RobotSubgraph> GridTeamAtTheOptimum(const Pose3& T_world_grid) {
  auto grid = ReadG2o(testing::SharedData("pgo3d_benchmarks/smallGrid3D.g2o").string());
  EXPECT_TRUE(grid.ok());
  PoseGraph optimum = grid->graph;
  EXPECT_TRUE(SolvePoseGraph(SolverOptions{}, &optimum).ok());
  for (const auto& [key, pose] : grid->graph.poses())
    EXPECT_TRUE(optimum.SetPose(key, (T_world_grid * optimum.pose(key)).Normalized()).ok());
  return *SplitContiguous(optimum, 3);
}

// Five coarse steps on the grid team after robot 1 was moved rigidly off the
// optimum (the same motion in the grid's frame wherever the grid is); returns
// the largest translation left from the optimum (m).
double ErrorAfterUndoingARigidMotionOfRobotOne(const Pose3& T_world_grid) {
  const std::vector<RobotSubgraph> team = GridTeamAtTheOptimum(T_world_grid);
  std::map<RobotId, std::map<Key, Pose3>> poses;
  for (const auto& sub : team) poses[sub.robot] = sub.inner.poses();
  const auto reference = poses;
  const Pose3 motion = T_world_grid * ExpSE3((Vector6d() << 0.5, -0.3, 0.2, 0.05, -0.04, 0.03).finished()) *
                       T_world_grid.Inverse();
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
    EXPECT_TRUE(delta.ok()) << delta.status().ToString();
    if (!delta.ok()) return 1e300;
    EXPECT_FALSE(delta->count(MakeKey(0, 0))) << "the pinned robot moved";
    EXPECT_EQ(delta->size(), 2u);
    for (auto& [r, p] : poses) ApplyCoarseCorrection(*delta, 0, &p);
  }
  double worst = 0.0;
  for (const auto& [r, p] : poses)
    for (const auto& [key, pose] : p) worst = std::max(worst, TranslationDistance(pose, reference.at(r).at(key)));
  return worst;
}

TEST(Coarse, UndoesARigidMotionOfOneRobot) {
  EXPECT_LT(ErrorAfterUndoingARigidMotionOfRobotOne(Pose3::Identity()), 1e-6);
}

// The step must not depend on where the world origin is: far from it a
// chunk's rotation carries the lever arm squared in H, and a ridge scaled by
// the largest diagonal then damps the step (it stalled parking-garage).
TEST(Coarse, UndoesARigidMotionOfOneRobotTwentyKilometresFromTheOrigin) {
  const Pose3 far(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                  Eigen::Vector3d(2e4, -1e4, 300.0));
  EXPECT_LT(ErrorAfterUndoingARigidMotionOfRobotOne(far), 1e-6);
}

// Two free chunks: `a` tied to a pinned chunk by a stiff link (1e6), `b`
// tied to `a` by a soft one (1e-6) that wants it 1 m along x. The exact
// Gauss-Newton step is a = 0, b = 1 m; a mode 1e12 times softer than the
// stiffest link is what parking-garage's bend looks like to the coarse system.
TEST(Coarse, TakesTheFullStepAlongAModeFarSofterThanTheStiffestLink) {
  const Key pinned = MakeKey(0, 0), a = MakeKey(1, 0), b = MakeKey(2, 0);
  const Matrix6d stiff = 1e6 * Matrix6d::Identity(), soft = 1e-6 * Matrix6d::Identity();
  const Vector6d x_unit = Vector6d::Unit(0);
  std::map<RobotId, CoarseContribution> shares;
  shares[0].pinned = {pinned};
  shares[0].hessian = {{pinned, pinned, stiff}, {pinned, a, -stiff}};
  shares[1].hessian = {{a, a, stiff + soft}, {a, b, -soft}};
  shares[1].gradient = {{a, soft * x_unit}};
  shares[2].hessian = {{b, b, soft}};
  shares[2].gradient = {{b, -soft * x_unit}};
  auto delta = SolveCoarse(shares, {0, 1, 2});
  ASSERT_TRUE(delta.ok()) << delta.status().ToString();
  EXPECT_LT((delta->at(b) - x_unit).norm(), 1e-6) << "b moved by " << delta->at(b).transpose();
  EXPECT_LT(delta->at(a).norm(), 1e-9) << "a moved by " << delta->at(a).transpose();
}

// A chunk with no constraint across its border neither moves nor makes the
// system singular.
TEST(Coarse, LeavesAnUntiedChunkAlone) {
  const Key a = MakeKey(1, 0), lone = MakeKey(1, 5);
  std::map<RobotId, CoarseContribution> shares;
  shares[0].pinned = {MakeKey(0, 0)};
  shares[0].hessian = {{MakeKey(0, 0), a, -Matrix6d::Identity()}};
  shares[1].hessian = {{a, a, Matrix6d::Identity()}, {lone, lone, Matrix6d::Zero()}};
  shares[1].gradient = {{a, Vector6d::Ones()}, {lone, Vector6d::Zero()}};
  auto delta = SolveCoarse(shares, {0, 1});
  ASSERT_TRUE(delta.ok()) << delta.status().ToString();
  EXPECT_LT((delta->at(a) + Vector6d::Ones()).norm(), 1e-6) << delta->at(a).transpose();
  EXPECT_EQ(delta->at(lone), Vector6d::Zero());
}

}  // namespace
}  // namespace cmap::consensus
