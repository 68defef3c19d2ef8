#include "geometry/pose3.h"

#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "geometry/so3.h"

namespace cmap {
namespace {

Vector6d RandomTwist(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = u(rng);
  return xi;
}

Eigen::Matrix4d TwistHat(const Vector6d& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.block<3, 3>(0, 0) = Hat(xi.tail<3>());
  m.block<3, 1>(0, 3) = xi.head<3>();
  return m;
}

TEST(Pose3, ExpMatchesMatrixExponentialOfTwist) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Vector6d xi = RandomTwist(rng);
    EXPECT_LT((ExpSE3(xi).Matrix() - TwistHat(xi).exp()).norm(), 1e-10);
  }
}

TEST(Pose3, LogInvertsExp) {
  std::mt19937 rng(4);
  for (int i = 0; i < 100; ++i) {
    const Vector6d xi = RandomTwist(rng);
    EXPECT_LT((LogSE3(ExpSE3(xi)) - xi).norm(), 1e-9) << xi.transpose();
  }
}

TEST(Pose3, ComposeAndInverseAgreeWithMatrices) {
  std::mt19937 rng(5);
  const Pose3 a = ExpSE3(RandomTwist(rng)), b = ExpSE3(RandomTwist(rng));
  EXPECT_LT(((a * b).Matrix() - a.Matrix() * b.Matrix()).norm(), 1e-12);
  EXPECT_LT((a.Inverse().Matrix() - a.Matrix().inverse()).norm(), 1e-12);
  const Eigen::Vector3d p(1, 2, 3);
  EXPECT_LT(((a * p) - (a.Matrix() * p.homogeneous()).head<3>()).norm(), 1e-12);
  EXPECT_LT(TranslationDistance(a * a.Inverse(), Pose3::Identity()), 1e-12);
  EXPECT_LT(RotationAngle(a * a.Inverse(), Pose3::Identity()), 1e-7);
}

TEST(Pose3, AdjointMovesTwistsAcrossAPose) {
  std::mt19937 rng(6);
  for (int i = 0; i < 50; ++i) {
    const Pose3 T = ExpSE3(RandomTwist(rng));
    const Vector6d xi = 0.3 * RandomTwist(rng);
    const Pose3 lhs = T * ExpSE3(xi) * T.Inverse();
    const Pose3 rhs = ExpSE3(Adjoint(T) * xi);
    EXPECT_LT((lhs.Matrix() - rhs.Matrix()).norm(), 1e-10);
  }
}

TEST(Pose3, ValidityRejectsNonFiniteAndNonUnit) {
  Pose3 p;
  EXPECT_TRUE(p.IsValid());
  p.translation.x() = std::nan("");
  EXPECT_FALSE(p.IsValid());
  Pose3 q(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(q.IsValid());
  EXPECT_TRUE(q.Normalized().IsValid());
}

}  // namespace
}  // namespace cmap
