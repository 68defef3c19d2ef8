#include "graph/covariance.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>

namespace cmap {
namespace {

// Fails the test unless `covariance` is refused with a message containing `reason`.
void ExpectRefused(const Matrix6d& covariance, const std::string& reason) {
  const auto information = InformationFromCovariance(covariance);
  ASSERT_FALSE(information.ok()) << "accepted, information:\n" << *information;
  EXPECT_EQ(information.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(information.status().message().find(reason), std::string::npos) << information.status().message();
}

// A random rotation of diag(eigenvalues): a covariance with those exact eigenvalues up to round-off.
Matrix6d Rotated(const Vector6d& eigenvalues, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  Matrix6d a;
  for (int i = 0; i < 36; ++i) a(i) = n(rng);
  const Matrix6d q = Eigen::HouseholderQR<Matrix6d>(a).householderQ();
  return q * eigenvalues.asDiagonal() * q.transpose();
}

TEST(Covariance, InvertsAWellConditionedCovariance) {
  Vector6d variances;
  variances << 0.01, 0.02, 0.04, 1e-4, 2e-4, 4e-4;
  const Matrix6d covariance = Rotated(variances, 1);
  const auto information = InformationFromCovariance(covariance);
  ASSERT_TRUE(information.ok()) << information.status().ToString();
  EXPECT_LT((*information * covariance - Matrix6d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(*information, information->transpose());
}

TEST(Covariance, AZeroVarianceIsNotPositiveDefinite) {
  Matrix6d covariance = Matrix6d::Identity();
  covariance(5, 5) = 0.0;
  ExpectRefused(covariance, "not positive definite");
}

TEST(Covariance, PerfectlyCorrelatedAxesAreNotPositiveDefinite) {
  Matrix6d covariance = Matrix6d::Identity() * 0.01;
  covariance(0, 1) = covariance(1, 0) = 0.01;
  ExpectRefused(covariance, "not positive definite");
}

TEST(Covariance, ASingularCovarianceWithRoundOffIsRefused) {
  // Rank 5 after a rotation: round-off leaves a smallest eigenvalue of about +-1e-17, which an
  // LDLT's pivot test passes and whose inverse has entries near 1e16.
  Vector6d variances;
  variances << 0.01, 0.02, 0.04, 1e-4, 2e-4, 0.0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const auto information = InformationFromCovariance(Rotated(variances, seed));
    ASSERT_FALSE(information.ok()) << "seed " << seed << ":\n" << *information;
  }
}

TEST(Covariance, ADenormalVarianceIsSingularToWorkingPrecision) {
  Matrix6d covariance = Matrix6d::Identity();
  covariance(2, 2) = 1e-320;
  ExpectRefused(covariance, "condition number");
}

TEST(Covariance, AnOverflowingInverseIsRefused) {
  ExpectRefused(Matrix6d::Identity() * 1e-310, "information has non-finite entries");
}

TEST(Covariance, NonFiniteOrAsymmetricIsRefused) {
  Matrix6d covariance = Matrix6d::Identity();
  covariance(3, 3) = std::nan("");
  ExpectRefused(covariance, "non-finite");
  covariance = Matrix6d::Identity();
  covariance(0, 4) = 0.5;
  ExpectRefused(covariance, "not symmetric");
  ExpectRefused(-Matrix6d::Identity(), "not positive definite");
}

}  // namespace
}  // namespace cmap
