#include "graph/chi2.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/so3.h"

namespace cmap {
namespace {

TEST(Chi2, TranslationErrorWeighsByInformation) {
  PoseConstraint c;
  c.from = 0;
  c.to = 1;
  c.T_from_to.translation = {1, 0, 0};
  c.information = Matrix6d::Identity() * 2.0;
  const Pose3 a, b(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3, 0, 0));
  EXPECT_NEAR(ConstraintChi2(c, a, b), 2.0 * 4.0, 1e-12);
}

TEST(Chi2, RotationErrorIsTheQuaternionVectorPart) {
  // g2o's error for a rotation theta about z is sin(theta / 2) on the z row.
  PoseConstraint c;
  c.from = 0;
  c.to = 1;
  c.information = Matrix6d::Identity() * 3.0;
  for (double theta : {0.1, 1.0, 3.0, -2.5}) {
    const Pose3 b(Eigen::Matrix3d(ExpSO3({0, 0, theta})), Eigen::Vector3d::Zero());
    EXPECT_NEAR(ConstraintChi2(c, Pose3(), b), 3.0 * std::pow(std::sin(theta / 2), 2), 1e-12)
        << theta;
  }
}

TEST(Chi2, AbsoluteConstraintMeasuresFromTheIdentity) {
  PoseConstraint c;
  c.from = kEnuBaseKey;
  c.to = 1;
  c.T_from_to.translation = {0, 0, 1};
  PoseGraph g;
  ASSERT_TRUE(g.AddPose(1, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 3))).ok());
  ASSERT_TRUE(g.AddConstraint(c).ok());
  EXPECT_NEAR(GraphChi2(g), 4.0, 1e-12);
}

TEST(Chi2, LandmarkErrorIsInThePoseFrame) {
  PoseGraph g;
  const Pose3 T(Eigen::Matrix3d(ExpSO3({0, 0, M_PI / 2})), Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(g.AddPose(0, T).ok());
  ASSERT_TRUE(g.AddLandmark(9, {1, 1, 0}).ok());  // (1, 0, 0) in the pose frame
  ASSERT_TRUE(g.AddLandmarkConstraint({0, 9, {1, 0, 0}, Eigen::Matrix3d::Identity()}).ok());
  EXPECT_NEAR(GraphChi2(g), 0.0, 1e-20);
}

}  // namespace
}  // namespace cmap

namespace cmap {
namespace {

// A pose tilted by theta about any horizontal axis and turned by any yaw
// costs information * sin(theta)^2 against a level prior; yaw alone is free.
TEST(Chi2, AnAttitudePriorCostsTheTiltAndNotTheYaw) {
  const AttitudePrior level{MakeKey(0, 0), Eigen::Vector3d::UnitZ(), 100.0};
  for (double yaw : {0.0, 1.0, -2.5}) {
    for (double theta : {0.0, 0.01, 0.3}) {
      const Eigen::Vector3d axis(std::cos(yaw + 0.4), std::sin(yaw + 0.4), 0.0);
      const Pose3 T(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(theta, axis)),
                    Eigen::Vector3d(5, -3, 2));
      EXPECT_NEAR(AttitudePriorChi2(level, T), 100.0 * std::pow(std::sin(theta), 2), 1e-12)
          << "yaw " << yaw << " tilt " << theta;
    }
  }
}

}  // namespace
}  // namespace cmap
