#include "matching/constraint.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "geometry/so3.h"
#include "graph/information.h"

namespace cmap::matching {
namespace {

// J^T J of a well-spread set of point-to-point residuals: full rank.
Matrix6d WellConditionedHessian() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) points.emplace_back(std::cos(i), std::sin(2.0 * i), 0.1 * i);
  std::vector<int> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  return PointToPointHessian(Pose3::Identity(), points, all);
}

double SmallestEigenvalue(const Matrix6d& m) {
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(m).eigenvalues()(0);
}

TEST(InformationFromHessian, IsSymmetricPositiveDefiniteAndPassesTheGraphCheck) {
  const Matrix6d information =
      InformationFromHessian(WellConditionedHessian(), 0.05, ConstraintOptions{});
  EXPECT_TRUE(CheckInformation(information).ok()) << CheckInformation(information).message();
  EXPECT_GT(SmallestEigenvalue(information), 0.0);
}

TEST(InformationFromHessian, ShrinksWithWorseFitness) {
  const Matrix6d H = WellConditionedHessian();
  const ConstraintOptions options;
  const Matrix6d good = InformationFromHessian(H, 0.02, options);
  const Matrix6d bad = InformationFromHessian(H, 0.10, options);
  // Loewner order: good - bad is positive definite, every direction less certain.
  EXPECT_GT(SmallestEigenvalue(good - bad), 0.0);
  EXPECT_NEAR(bad.trace() / good.trace(), 0.04, 1e-12);  // (0.02 / 0.10)^2
  // Below min_sigma_m the fit does not make the constraint arbitrarily confident.
  EXPECT_TRUE(InformationFromHessian(H, 1e-9, options)
                  .isApprox(InformationFromHessian(H, options.min_sigma_m, options)));
}

TEST(PointToPointHessian, IsIndependentOfTheRotationAndNeedsThreePoints) {
  const std::vector<Eigen::Vector3d> points = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  const Pose3 T(Eigen::Matrix3d(ExpSO3({0.4, 0.1, -1.0})), Eigen::Vector3d(3, 2, 1));
  const Matrix6d a = PointToPointHessian(Pose3::Identity(), points, {0, 1, 2});
  EXPECT_TRUE(a.isApprox(PointToPointHessian(T, points, {0, 1, 2})));
  EXPECT_GT(SmallestEigenvalue(a), 1e-6);
  EXPECT_LT(SmallestEigenvalue(PointToPointHessian(T, points, {0, 1})), 1e-9);  // two points
}

TEST(ApplyGates, EachGateRejectsWithItsTermination) {
  const Matrix6d H = WellConditionedHessian();
  ConstraintOptions options;
  const auto icp = Refinement::kIcpPointToPlane;
  std::string why;
  EXPECT_EQ(ApplyGates(icp, 500, 0.8, 0.05, H, options, &why), MatchTermination::kAccepted);
  EXPECT_TRUE(why.empty());
  EXPECT_EQ(ApplyGates(icp, 50, 0.8, 0.05, H, options, &why), MatchTermination::kTooFewInliers);
  EXPECT_NE(why.find("50 inliers"), std::string::npos) << why;
  EXPECT_EQ(ApplyGates(icp, 500, 0.1, 0.05, H, options, nullptr), MatchTermination::kTooFewInliers);
  EXPECT_EQ(ApplyGates(icp, 500, 0.8, 0.5, H, options, &why), MatchTermination::kFitnessTooHigh);
  EXPECT_EQ(ApplyGates(icp, 500, 0.8, std::nan(""), H, options, nullptr),
            MatchTermination::kFitnessTooHigh);
  Matrix6d flat = H;
  flat.row(5).setZero();
  flat.col(5).setZero();
  EXPECT_EQ(ApplyGates(icp, 500, 0.8, 0.05, flat, options, &why), MatchTermination::kDegenerate);
  // Keypoints-only matches have their own, smaller inlier gate and no overlap gate.
  EXPECT_EQ(ApplyGates(Refinement::kKeypointsOnly, 12, 0.0, 0.2, H, options, nullptr),
            MatchTermination::kAccepted);
  EXPECT_EQ(ApplyGates(Refinement::kKeypointsOnly, 5, 0.0, 0.2, H, options, nullptr),
            MatchTermination::kTooFewInliers);
}

}  // namespace
}  // namespace cmap::matching
