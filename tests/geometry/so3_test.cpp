#include "geometry/so3.h"

#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/MatrixFunctions>

namespace cmap {
namespace {

Eigen::Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(So3, ExpMatchesMatrixExponential) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d w = RandomVector(rng, 2.0);
    const Eigen::Matrix3d expected = Hat(w).exp();
    EXPECT_LT((ExpSO3(w) - expected).norm(), 1e-12) << "omega " << w.transpose();
  }
}

TEST(So3, LogInvertsExpIncludingNearZeroAndNearPi) {
  std::mt19937 rng(2);
  std::vector<Eigen::Vector3d> cases = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-9, 0, 0),
                                        Eigen::Vector3d(0, 0, M_PI - 1e-7),
                                        Eigen::Vector3d(0.3, -0.2, 0.1)};
  for (int i = 0; i < 100; ++i) {
    Eigen::Vector3d w = RandomVector(rng, 1.0);
    cases.push_back(w.normalized() * std::uniform_real_distribution<double>(0, M_PI - 1e-3)(rng));
  }
  for (const auto& w : cases) {
    EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), 1e-8) << "omega " << w.transpose();
  }
}

TEST(So3, ExpDerivativeAtZeroIsHat) {
  // d/dt exp(t [w]x) at t = 0 equals [w]x: central differences.
  const Eigen::Vector3d w(0.4, -1.1, 0.7);
  const double h = 1e-6;
  const Eigen::Matrix3d numeric = (ExpSO3(h * w) - ExpSO3(-h * w)) / (2 * h);
  EXPECT_LT((numeric - Hat(w)).norm(), 1e-8);
}

TEST(So3, ProjectionRecoversRotationFromNoisyMatrix) {
  const Eigen::Matrix3d R = ExpSO3({0.3, 0.5, -0.2});
  Eigen::Matrix3d noisy = R;
  noisy(0, 1) += 1e-3;
  const Eigen::Matrix3d P = ProjectToSO3(noisy);
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
  EXPECT_LT((P * P.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT(ChordalDistance(P, R), 2e-3);
  // A reflection is mapped to a proper rotation, not kept.
  EXPECT_GT(ProjectToSO3(-Eigen::Matrix3d::Identity()).determinant(), 0.0);
}

TEST(So3, ChordalDistanceOfAngleTheta) {
  // ||R1 - R2||_F = 2 sqrt(2) sin(theta / 2).
  const double theta = 0.8;
  EXPECT_NEAR(ChordalDistance(Eigen::Matrix3d::Identity(), ExpSO3({0, 0, theta})),
              2.0 * std::sqrt(2.0) * std::sin(theta / 2), 1e-12);
}

TEST(So3, CanonicalQuaternionHasNonNegativeW) {
  const Eigen::Quaterniond q(-0.5, 0.5, 0.5, 0.5);
  const Eigen::Quaterniond c = CanonicalQuaternion(q);
  EXPECT_GE(c.w(), 0.0);
  EXPECT_NEAR(c.angularDistance(q), 0.0, 1e-12);
}

}  // namespace
}  // namespace cmap
