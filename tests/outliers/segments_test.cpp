#include "outliers/segments.h"

#include <gtest/gtest.h>

#include "outliers/synthetic_team.h"

namespace cmap::outliers {
namespace {

using testing::MakeRobot;
using testing::Noise;

TEST(TangentCovariance, ConvertsG2oQuaternionInformationToAngles) {
  auto c = TangentCovariance(testing::G2oInformation(0.1, 0.01));
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR((*c)(0, 0), 0.01, 1e-15);
  EXPECT_NEAR((*c)(5, 5), 1e-4, 1e-18);  // g2o's 4e4 on the half angle is 1e4 on the angle
  Matrix6d indefinite = Matrix6d::Identity();
  indefinite(2, 2) = -1.0;
  EXPECT_FALSE(TangentCovariance(indefinite).ok());
  EXPECT_FALSE(TangentCovariance(Matrix6d::Zero()).ok());
}

TEST(OdometryChain, SegmentEqualsComposingItsSteps) {
  std::mt19937 rng(3);
  const auto robot = MakeRobot(0, 40, Pose3::Identity(), Noise{}, rng);
  auto chain = OdometryChain::Build(robot.graph);
  ASSERT_TRUE(chain.ok());
  const int i = 7, j = 31;
  RelativePose direct;  // identity, zero covariance
  for (const auto& c : robot.graph.constraints()) {
    if (KeyIndex(c.from) < i || KeyIndex(c.to) > j) continue;
    direct = Compose(direct, {c.T_from_to, *TangentCovariance(c.information)});
  }
  auto segment = chain->Between(MakeKey(0, i), MakeKey(0, j));
  ASSERT_TRUE(segment.ok());
  EXPECT_LT(TranslationDistance(segment->T_from_to, direct.T_from_to), 1e-9);
  EXPECT_LT((segment->covariance - direct.covariance).norm(), 1e-9 * direct.covariance.norm());
  auto back = chain->Between(MakeKey(0, j), MakeKey(0, i));
  ASSERT_TRUE(back.ok());
  EXPECT_LT(TranslationDistance(back->T_from_to, direct.T_from_to.Inverse()), 1e-9);
  EXPECT_LT((back->covariance - Inverse(direct).covariance).norm(), 1e-9 * direct.covariance.norm());
}

// Monte Carlo: the spread of re-sampled odometry compositions around the
// composed mean matches the first-order covariance.
TEST(OdometryChain, CovarianceMatchesMonteCarlo) {
  std::mt19937 rng(5);
  Noise noise;
  noise.odometry_t = 0.02;
  noise.odometry_r = 0.02;
  const auto robot = MakeRobot(0, 12, Pose3::Identity(), noise, rng);
  auto segment = SegmentBetween(robot.graph, MakeKey(0, 1), MakeKey(0, 11));
  ASSERT_TRUE(segment.ok());
  const Matrix6d step_cov = testing::TangentCovariance(noise.odometry_t, noise.odometry_r);
  Matrix6d sample = Matrix6d::Zero();
  const int kSamples = 20000;
  for (int s = 0; s < kSamples; ++s) {
    Pose3 T;
    for (const auto& c : robot.graph.constraints()) {
      if (KeyIndex(c.from) < 1 || KeyIndex(c.to) > 11) continue;
      T = T * (c.T_from_to * ExpSE3(testing::Sample(step_cov, rng)));
    }
    const Vector6d d = LogSE3(segment->T_from_to.Inverse() * T);
    sample += d * d.transpose() / kSamples;
  }
  for (int r = 0; r < 6; ++r) {
    EXPECT_NEAR(sample(r, r), segment->covariance(r, r), 0.05 * segment->covariance(r, r)) << "row " << r;
  }
  EXPECT_LT((sample - segment->covariance).norm(), 0.05 * segment->covariance.norm());
}

TEST(OdometryChain, NamesMissingVerticesAndBrokenChains) {
  std::mt19937 rng(9);
  const auto robot = MakeRobot(2, 10, Pose3::Identity(), Noise{}, rng);
  PoseGraph broken;
  for (const auto& [k, p] : robot.graph.poses()) (void)broken.AddPose(k, p);
  for (const auto& c : robot.graph.constraints())
    if (KeyIndex(c.from) != 4) (void)broken.AddConstraint(c);
  auto chain = OdometryChain::Build(broken);
  ASSERT_TRUE(chain.ok());
  EXPECT_EQ(chain->num_pieces(), 2);
  EXPECT_TRUE(chain->Between(MakeKey(2, 0), MakeKey(2, 4)).ok());
  auto across = chain->Between(MakeKey(2, 1), MakeKey(2, 8));
  EXPECT_EQ(across.status().code(), StatusCode::kNotFound);
  EXPECT_NE(across.status().message().find("no odometry path"), std::string::npos);
  auto unknown = chain->Between(MakeKey(2, 1), MakeKey(2, 99));
  EXPECT_EQ(unknown.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("c99"), std::string::npos) << unknown.status().message();
  auto same = chain->Between(MakeKey(2, 3), MakeKey(2, 3));
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->covariance, Matrix6d::Zero());
}

}  // namespace
}  // namespace cmap::outliers
