#include "outliers/consistency.h"

#include <gtest/gtest.h>

#include "outliers/chi2_quantile.h"
#include "outliers/synthetic_team.h"

namespace cmap::outliers {
namespace {

using testing::MakeRobot;
using testing::MakeSeparator;
using testing::Noise;

struct Pair {
  testing::SyntheticRobot a, b;
};

Pair MakePair(std::mt19937& rng, const Noise& noise) {
  return {MakeRobot(0, 20, Pose3::Identity(), noise, rng),
          MakeRobot(1, 20, testing::RandomPose(rng, 3.0), noise, rng)};
}

StatusOr<CycleResult> Cycle(const Pair& p, const PoseConstraint& z_ik, const PoseConstraint& z_jl) {
  const auto a = *OdometryChain::Build(p.a.graph);
  const auto b = *OdometryChain::Build(p.b.graph);
  return EvaluateCycle({z_ik.T_from_to, *TangentCovariance(z_ik.information)}, *b.Between(z_ik.to, z_jl.to),
                       {z_jl.T_from_to, *TangentCovariance(z_jl.information)}, *a.Between(z_jl.from, z_ik.from));
}

TEST(EvaluateCycle, ExactMeasurementsCloseTheCycle) {
  std::mt19937 rng(1);
  Noise exact{1e-9, 1e-9, 0.1, 0.01};
  const Pair p = MakePair(rng, exact);
  Noise none = exact;
  none.separator_t = none.separator_r = 1e-12;
  const auto z_ik = MakeSeparator(p.a, 3, p.b, 15, false, none, rng);
  const auto z_jl = MakeSeparator(p.a, 12, p.b, 4, false, none, rng);
  auto c = Cycle(p, z_ik, z_jl);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_LT(c->error.norm(), 1e-7);
}

// The distance of cycles whose measurements are drawn from their stated
// covariances is chi-square with 6 dof: this checks the whole first-order
// propagation (segments, inverse, adjoints, the g2o half-angle convention).
TEST(EvaluateCycle, NoisyInliersFollowChiSquareSix) {
  std::mt19937 rng(2);
  Noise noise;
  noise.odometry_t = 0.03;
  noise.odometry_r = 0.01;
  const int kSamples = 3000;
  double sum = 0.0;
  int below95 = 0;
  const double q95 = *Chi2Quantile(0.95, 6);
  for (int s = 0; s < kSamples; ++s) {
    const Pair p = MakePair(rng, noise);
    const auto z_ik = MakeSeparator(p.a, 2, p.b, 17, false, noise, rng);
    const auto z_jl = MakeSeparator(p.a, 14, p.b, 6, false, noise, rng);
    auto c = Cycle(p, z_ik, z_jl);
    ASSERT_TRUE(c.ok());
    sum += c->mahalanobis2;
    below95 += c->mahalanobis2 < q95 ? 1 : 0;
  }
  // chi2_6 has mean 6 (sd of the mean sqrt(12 / 3000) = 0.063) and 95 % below q95 (sd 0.4 %).
  EXPECT_NEAR(sum / kSamples, 6.0, 0.3);
  EXPECT_NEAR(static_cast<double>(below95) / kSamples, 0.95, 0.015);
}

TEST(EvaluateCycle, PerturbedSeparatorIsFarOutside) {
  std::mt19937 rng(4);
  const Noise noise;
  const Pair p = MakePair(rng, noise);
  const auto z_ik = MakeSeparator(p.a, 3, p.b, 15, false, noise, rng);
  auto z_jl = MakeSeparator(p.a, 12, p.b, 4, false, noise, rng);
  const double before = Cycle(p, z_ik, z_jl)->mahalanobis2;
  z_jl.T_from_to = z_jl.T_from_to * ExpSE3((Vector6d() << 3.0, 0, 0, 0, 0, 0).finished());
  const double after = Cycle(p, z_ik, z_jl)->mahalanobis2;
  EXPECT_LT(before, *Chi2Quantile(0.99, 6));
  EXPECT_GT(after, 2 * *Chi2Quantile(0.99, 6));
}

TEST(EvaluateCycle, RefusesASingularCycleCovariance) {
  const RelativePose zero{Pose3::Identity(), Matrix6d::Zero()};
  auto c = EvaluateCycle(zero, zero, zero, zero);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("not positive definite"), std::string::npos);
  RelativePose nan = zero;
  nan.covariance(0, 0) = std::nan("");
  EXPECT_FALSE(EvaluateCycle(nan, zero, zero, zero).ok());
}

}  // namespace
}  // namespace cmap::outliers
