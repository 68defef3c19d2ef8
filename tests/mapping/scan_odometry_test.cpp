#include "mapping/scan_odometry.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "geometry/so3.h"
#include "matching/synthetic_clouds.h"

namespace cmap::mapping {
namespace {

Matrix6d Diagonal(double translation, double rotation) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(translation), Eigen::Vector3d::Constant(rotation);
  return d.asDiagonal();
}

const Pose3 kWheel(Eigen::Matrix3d(ExpSO3({0.0, 0.0, 0.05})), Eigen::Vector3d(0.85, 0.02, 0.0));

TEST(FuseIncrements, EqualInformationsMeetHalfWay) {
  const Vector6d delta = (Vector6d() << 0.04, -0.02, 0.01, 0.002, -0.001, 0.004).finished();
  const Pose3 scan = kWheel * ExpSE3(delta);
  const FusedIncrement f = FuseIncrements(kWheel, Diagonal(400, 1e4), scan, Diagonal(400, 1e4));
  const Vector6d got = LogSE3(kWheel.Inverse() * f.T_previous_current);
  EXPECT_LT((got - 0.5 * delta).norm(), 1e-12) << got.transpose();
  EXPECT_LT((f.information - Diagonal(800, 2e4)).norm(), 1e-9);
}

TEST(FuseIncrements, EachDirectionFollowsTheMeasurementThatSeesIt) {
  // The registration sees lateral, vertical, roll and pitch (terrain
  // relief) but not along-track or yaw (flat ground): those stay the wheel's.
  Vector6d seen;
  seen << 0, 1e6, 1e6, 1e6, 1e6, 0;
  const Vector6d delta = (Vector6d() << 0.1, 0.03, -0.02, 0.003, 0.002, 0.01).finished();
  const FusedIncrement f =
      FuseIncrements(kWheel, Diagonal(100, 1e3), kWheel * ExpSE3(delta), Matrix6d(seen.asDiagonal()));
  const Vector6d got = LogSE3(kWheel.Inverse() * f.T_previous_current);
  EXPECT_NEAR(got(0), 0.0, 1e-9);
  EXPECT_NEAR(got(5), 0.0, 1e-9);
  for (int i = 1; i < 5; ++i) EXPECT_NEAR(got(i), delta(i), 0.002 * std::abs(delta(i)) + 1e-6) << i;
}

TEST(FuseIncrements, NoScanInformationKeepsTheWheelIncrement) {
  const Pose3 scan = kWheel * ExpSE3((Vector6d() << 1, 1, 1, 0.1, 0.1, 0.1).finished());
  const FusedIncrement f = FuseIncrements(kWheel, Diagonal(100, 1e3), scan, Matrix6d::Zero());
  EXPECT_LT(TranslationDistance(f.T_previous_current, kWheel), 1e-12);
  EXPECT_LT(RotationAngle(f.T_previous_current, kWheel), 1e-12);
}

// The box scene seen from two vertex frames `truth` apart, each as its own
// scan: the registration recovers truth from a wheel guess a few centimetres
// and a degree off, and refuses it when the guess is further off than the gates.
class RegisterConsecutiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    matching::PointCloud previous = matching::testing::MakeBoxScene(0.05f);
    matching::PointCloud current;
    const Pose3 T_current_previous = truth_.Inverse();
    for (const Eigen::Vector3f& p : previous.points) {
      current.points.push_back((T_current_previous * p.cast<double>()).cast<float>());
    }
    current.sensor_origin = (T_current_previous * previous.sensor_origin.cast<double>()).cast<float>();
    preprocess_.voxel_size_m = 0.1;
    preprocess_.normal_radius_m = 0.3;
    auto target = ScanSurface(previous, preprocess_);
    auto source = ScanSurface(current, preprocess_);
    ASSERT_TRUE(target.ok() && source.ok());
    target_ = std::make_unique<matching::IcpTarget>(std::move(*target));
    source_ = std::move(*source);
    icp_.source_voxel_size_m = 0.2;
    icp_.max_correspondence_distance_m = 0.5;
    icp_.final_correspondence_distance_m = 0.2;
    icp_.cauchy_scale_m = 0.05;
  }

  const Pose3 truth_{Eigen::Matrix3d(ExpSO3({0.01, -0.005, 0.04})), Eigen::Vector3d(0.8, 0.05, 0.02)};
  matching::PreprocessOptions preprocess_;
  matching::IcpOptions icp_;
  matching::ConstraintOptions constraint_;
  ScanOdometryOptions options_;
  std::unique_ptr<matching::IcpTarget> target_;
  matching::SurfaceCloud source_;
};

TEST_F(RegisterConsecutiveTest, RecoversTheMotionFromAWheelGuess) {
  const Pose3 wheel = truth_ * ExpSE3((Vector6d() << 0.05, -0.03, 0.0, 0.0, 0.0, 0.015).finished());
  const ScanRegistration r = RegisterConsecutive(*target_, source_, wheel, options_, icp_, constraint_);
  ASSERT_TRUE(r.accepted) << r.message;
  EXPECT_LT(TranslationDistance(r.T_previous_current, truth_), 0.005);
  EXPECT_LT(RotationAngle(r.T_previous_current, truth_), 0.001);
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(r.information);
  EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
}

TEST_F(RegisterConsecutiveTest, RefusesAnAlignmentFurtherFromTheWheelThanTheGate) {
  // Converges to the truth, which is 0.2 m from this guess: beyond a 0.1 m gate.
  const Pose3 wheel = truth_ * ExpSE3((Vector6d() << 0.2, 0.0, 0.0, 0.0, 0.0, 0.0).finished());
  options_.gate_m = 0.1;
  const ScanRegistration r = RegisterConsecutive(*target_, source_, wheel, options_, icp_, constraint_);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.message.find("from the wheel increment"), std::string::npos) << r.message;
  EXPECT_TRUE(r.information.isZero());
}

TEST(ScanOdometryOptions, NamesTheBadField) {
  ScanOdometryOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.information_scale = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("information_scale"), std::string::npos);
  o = {};
  o.map_length_m = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("map_length_m"), std::string::npos);
}

}  // namespace
}  // namespace cmap::mapping
