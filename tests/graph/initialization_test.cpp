#include "graph/initialization.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "geometry/so3.h"

namespace cmap {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

// A random graph over `n` poses with true poses spread over `spread_m` and
// arbitrary rotations: an odometry chain plus `loops` random loop closures,
// measured from the truth with Gaussian noise (zero: exact), information
// 100 for translation and 1000 for rotation. Pose 0 is fixed at its truth,
// the rest start at the identity.
struct RandomGraph {
  std::map<Key, Pose3> truth;
  PoseGraph graph;

  RandomGraph(int n, int loops, double sigma_m, double sigma_rad, unsigned seed,
              double spread_m = 10.0) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Vector3d t(spread_m * g(rng), spread_m * g(rng), spread_m * g(rng));
      truth[static_cast<Key>(i)] = Pose3(Eigen::Matrix3d(ExpSO3(angle(rng) * axis)), t);
      EXPECT_TRUE(graph.AddPose(static_cast<Key>(i), i == 0 ? truth.at(0) : Pose3()).ok());
    }
    EXPECT_TRUE(graph.SetFixed(0).ok());
    auto add = [&](Key a, Key b, ConstraintKind kind) {
      Vector6d noise;
      for (int k = 0; k < 6; ++k) noise(k) = g(rng) * (k < 3 ? sigma_m : sigma_rad);
      PoseConstraint c;
      c.from = a;
      c.to = b;
      c.kind = kind;
      c.T_from_to = truth.at(a).Inverse() * truth.at(b) * ExpSE3(noise);
      c.information.diagonal() << 100, 100, 100, 1000, 1000, 1000;
      EXPECT_TRUE(graph.AddConstraint(c).ok());
    };
    for (int i = 0; i + 1 < n; ++i)
      add(static_cast<Key>(i), static_cast<Key>(i + 1), ConstraintKind::kOdometry);
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int l = 0; l < loops; ++l) {
      const int a = pick(rng), b = pick(rng);
      if (std::abs(a - b) > 1)
        add(static_cast<Key>(a), static_cast<Key>(b), ConstraintKind::kLoopClosure);
    }
  }
  double MaxRotationError() const {
    double worst = 0.0;
    for (const auto& [key, pose] : graph.poses())
      worst = std::max(worst, RotationAngle(pose, truth.at(key)));
    return worst;
  }
  double MaxTranslationError() const {
    double worst = 0.0;
    for (const auto& [key, pose] : graph.poses())
      worst = std::max(worst, TranslationDistance(pose, truth.at(key)));
    return worst;
  }
};

// Exact relative measurements make the true rotations the relaxation's
// exact solution (every residual R_j - R_i R_ij vanishes), already on SO(3),
// and the true translations the linear problem's.
TEST(Initialization, ChordalRecoversExactRotationsAndTranslations) {
  for (const ChordalWeights weights : {ChordalWeights::kInformation, ChordalWeights::kUnit}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      RandomGraph r(60, 40, 0.0, 0.0, seed);
      ASSERT_TRUE(InitializeChordal(&r.graph, weights).ok());
      EXPECT_LT(r.MaxRotationError(), 1e-9) << "seed " << seed;
      EXPECT_LT(r.MaxTranslationError(), 1e-9) << "seed " << seed;
      EXPECT_EQ(r.graph.pose(0).translation, r.truth.at(0).translation) << "fixed pose moved";
    }
  }
}

// With 1 cm / 10 mrad noise per measurement (poses 2 m apart) the estimate
// stays close to the truth, far closer than chaining the same measurements
// along the odometry edges (dead reckoning, whose error grows along the
// chain). Measured over these seeds, worst pose: rotation 0.031-0.039 rad
// (chained 0.14-0.23), translation 0.13-0.25 m (chained 0.69-1.08); ratios
// at most 0.28 and 0.36.
TEST(Initialization, ChordalWithNoisyMeasurementsLandsCloseToTheTruth) {
  for (unsigned seed : {4u, 5u, 6u, 7u, 8u, 9u}) {
    RandomGraph chordal(60, 40, 0.01, 0.01, seed, 2.0);
    RandomGraph chained = chordal;
    ASSERT_TRUE(InitializeChordal(&chordal.graph).ok());
    ASSERT_TRUE(InitializeByOdometry(&chained.graph).ok());
    const double rotation = chordal.MaxRotationError(), translation = chordal.MaxTranslationError();
    EXPECT_LT(rotation, 0.05) << "seed " << seed;
    EXPECT_LT(rotation, 0.5 * chained.MaxRotationError())
        << "seed " << seed << ": chordal " << rotation;
    EXPECT_LT(translation, 0.5 * chained.MaxTranslationError())
        << "seed " << seed << ": chordal " << translation;
  }
}

// Information weighting: a loop closure 1 rad off but with a tiny
// information barely moves the kInformation solution; with unit weights it
// counts as much as any odometry edge.
TEST(Initialization, InformationWeightsDiscountAnUncertainConstraint) {
  auto run = [](ChordalWeights weights) {
    RandomGraph r(20, 0, 0.0, 0.0, 7);
    PoseConstraint bad;
    bad.from = 2;
    bad.to = 15;
    bad.kind = ConstraintKind::kLoopClosure;
    bad.T_from_to = r.truth.at(2).Inverse() * r.truth.at(15) *
                    ExpSE3((Vector6d() << 5, 0, 0, 1, 0, 0).finished());
    bad.information = 1e-4 * Matrix6d::Identity();
    EXPECT_TRUE(r.graph.AddConstraint(bad).ok());
    EXPECT_TRUE(InitializeChordal(&r.graph, weights).ok());
    return r.MaxRotationError();
  };
  const double weighted = run(ChordalWeights::kInformation), unit = run(ChordalWeights::kUnit);
  EXPECT_LT(weighted, 1e-3);
  EXPECT_GT(unit, 0.05);
}

// An absolute constraint (from the ENU base) anchors a graph with no fixed
// pose; a vertex no constraint touches keeps its pose.
TEST(Initialization, ChordalAnchorsOnAbsoluteConstraintsAndLeavesIsolatedVerticesAlone) {
  RandomGraph r(10, 5, 0.0, 0.0, 8);
  ASSERT_TRUE(r.graph.SetFixed(0, false).ok());
  PoseConstraint prior;
  prior.from = kEnuBaseKey;
  prior.to = 0;
  prior.T_from_to = r.truth.at(0);
  ASSERT_TRUE(r.graph.AddConstraint(prior).ok());
  ASSERT_TRUE(r.graph.SetPose(0, Pose3()).ok());
  const Pose3 lonely(Eigen::Matrix3d(ExpSO3(Eigen::Vector3d(0.1, 0.2, 0.3))),
                     Eigen::Vector3d(4, 5, 6));
  ASSERT_TRUE(r.graph.AddPose(99, lonely).ok());
  ASSERT_TRUE(InitializeChordal(&r.graph).ok());
  EXPECT_EQ(r.graph.pose(99).translation, lonely.translation);
  EXPECT_EQ(r.graph.pose(99).rotation.coeffs(), lonely.rotation.coeffs());
  for (const auto& [key, pose] : r.truth) {
    EXPECT_LT(TranslationDistance(r.graph.pose(key), pose), 1e-9) << key;
    EXPECT_LT(RotationAngle(r.graph.pose(key), pose), 1e-9) << key;
  }
}

// Degenerate inputs: nothing to solve is not an error; a component with
// neither a fixed pose nor an absolute constraint has no gauge, and the
// header promises a failure rather than arbitrary poses.
TEST(Initialization, ChordalDegenerateInputs) {
  PoseGraph empty;
  EXPECT_TRUE(InitializeChordal(&empty).ok());
  PoseGraph lone;
  ASSERT_TRUE(lone.AddPose(3, Pose3()).ok());
  EXPECT_TRUE(InitializeChordal(&lone).ok());
  RandomGraph r(10, 3, 0.0, 0.0, 9);
  ASSERT_TRUE(r.graph.SetFixed(0, false).ok());
  EXPECT_FALSE(InitializeChordal(&r.graph).ok()) << "no gauge";
}

TEST(Initialization, OdometryChainingRecoversExactPosesAndPrefersOdometryEdges) {
  RandomGraph r(30, 0, 0.0, 0.0, 10);
  // A wrong loop closure straight from 0 to 29: chaining must go the long
  // way round over odometry edges, not take this shortcut.
  PoseConstraint wrong;
  wrong.from = 0;
  wrong.to = 29;
  wrong.kind = ConstraintKind::kLoopClosure;
  wrong.T_from_to = Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3));
  ASSERT_TRUE(r.graph.AddConstraint(wrong).ok());
  ASSERT_TRUE(InitializeByOdometry(&r.graph).ok());
  EXPECT_LT(r.MaxTranslationError(), 1e-9);
  EXPECT_LT(r.MaxRotationError(), 1e-9);
}

TEST(Initialization, ChainPosesReachesWhatItCanAndKeepsTheKnownPoses) {
  RandomGraph r(6, 0, 0.0, 0.0, 11);
  // Vertex 7 only through a loop closure from 5; vertex 8 through nothing.
  r.truth[7] = r.truth.at(5) * Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0));
  PoseConstraint loop;
  loop.from = 5;
  loop.to = 7;
  loop.kind = ConstraintKind::kLoopClosure;
  loop.T_from_to = r.truth.at(5).Inverse() * r.truth.at(7);
  std::vector<PoseConstraint> constraints = r.graph.constraints();
  constraints.push_back(loop);
  const Pose3 known(Eigen::Matrix3d::Identity(),
                    Eigen::Vector3d(7, 7, 7));  // not the truth: kept as given
  const std::map<Key, Pose3> chained = ChainPoses({{0, r.truth.at(0)}, {8, known}}, constraints);
  EXPECT_EQ(chained.size(), 8u);  // 0..5, 7 and the known 8
  EXPECT_EQ(chained.at(8).translation, known.translation);
  for (const Key k : {0, 1, 2, 3, 4, 5, 7}) {
    EXPECT_LT(TranslationDistance(chained.at(k), r.truth.at(k)), 1e-9) << k;
  }
  EXPECT_TRUE(ChainPoses({}, constraints).empty()) << "nothing known, nothing reached";
  // An absolute constraint places its vertex directly.
  PoseConstraint prior;
  prior.from = kEnuBaseKey;
  prior.to = 3;
  prior.T_from_to = r.truth.at(3);
  const auto from_prior = ChainPoses({}, {prior, constraints[3]});  // 3 -> 4
  ASSERT_EQ(from_prior.size(), 2u);
  EXPECT_LT(TranslationDistance(from_prior.at(4), r.truth.at(4)), 1e-9);
}

TEST(Initialization, AnchorComponentsFixesTheLowestKeyOfEachUnanchoredComponent) {
  PoseGraph g;
  for (Key k : {1, 2, 3, 10, 11, 20, 21, 30}) ASSERT_TRUE(g.AddPose(k, Pose3()).ok());
  auto link = [&](Key a, Key b) {
    PoseConstraint c;
    c.from = a;
    c.to = b;
    ASSERT_TRUE(g.AddConstraint(c).ok());
  };
  link(3, 2);
  link(2, 1);  // component {1, 2, 3}: unanchored, gets 1
  link(10, 11);
  ASSERT_TRUE(g.SetFixed(11).ok());  // component {10, 11}: already anchored
  link(21, 20);                      // component {20, 21}: anchored by a prior on 21
  PoseConstraint prior;
  prior.from = kEnuBaseKey;
  prior.to = 21;
  ASSERT_TRUE(g.AddConstraint(prior).ok());
  // 30 touches no constraint: nothing to anchor.
  EXPECT_THAT(AnchorComponents(&g), ElementsAre(1));
  EXPECT_TRUE(g.IsFixed(1));
  EXPECT_FALSE(g.IsFixed(30));
  EXPECT_THAT(AnchorComponents(&g), IsEmpty()) << "idempotent";
}

}  // namespace
}  // namespace cmap
