// peers/ros2/conversions: ROS 2 messages <-> CMAP's plain types. Clouds of every layout CMAP
// claims to read (float32 or float64 coordinates at any offsets, packed rgb as float32 or
// uint32, intensity of any numeric type, organised rows with padding), NaN points,
// odometry, detections and transforms, and every named reason a malformed message is
// refused with.
#include "peers/ros2/conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace cmap::peers::ros2 {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace pf = sensor_msgs::msg::PointField_Constants;

sensor_msgs::msg::PointField Field(const char* name, std::uint32_t offset, std::uint8_t datatype) {
  sensor_msgs::msg::PointField f;
  f.name(name);
  f.offset(offset);
  f.datatype(datatype);
  f.count(1);
  return f;
}

template <typename T>
void Store(sensor_msgs::msg::PointCloud2* cloud, std::size_t byte, T value) {
  std::memcpy(cloud->data().data() + byte, &value, sizeof value);
}

// height x width points, point_step 32, row_step padded by 8 bytes: z (float64) at 0, x
// (float64) at 8, rgb (uint32) at 16, y (float32) at 20, intensity (uint16) at 24. Point
// (r, c) is at (c, r, 0.5 * c), colour (r, c, 7), intensity 100 + c.
sensor_msgs::msg::PointCloud2 OddLayoutCloud(std::uint32_t height, std::uint32_t width) {
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header().stamp().sec(1700000000);
  cloud.header().stamp().nanosec(250000000);
  cloud.header().frame_id("reu1/lidar");
  cloud.height(height);
  cloud.width(width);
  cloud.fields({Field("z", 0, pf::FLOAT64), Field("x", 8, pf::FLOAT64),
                Field("rgb", 16, pf::UINT32), Field("y", 20, pf::FLOAT32),
                Field("intensity", 24, pf::UINT16)});
  cloud.point_step(32);
  cloud.row_step(32 * width + 8);
  cloud.data().assign(std::size_t(cloud.row_step()) * height, 0xAB);
  for (std::uint32_t r = 0; r < height; ++r) {
    for (std::uint32_t c = 0; c < width; ++c) {
      const std::size_t p = std::size_t(r) * cloud.row_step() + std::size_t(c) * 32;
      Store(&cloud, p + 0, 0.5 * c);
      Store(&cloud, p + 8, double(c));
      Store(&cloud, p + 16, (std::uint32_t{r} << 16) | (std::uint32_t{c} << 8) | 7u);
      Store(&cloud, p + 20, float(r));
      Store(&cloud, p + 24, static_cast<std::uint16_t>(100 + c));
    }
  }
  return cloud;
}

TEST(Ros2CloudIn, ReadsAnyFieldOrderTypesAndRowPadding) {
  const auto cloud = FromRos2(OddLayoutCloud(2, 3), {});
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_DOUBLE_EQ(cloud->stamp_s, 1700000000.25);
  EXPECT_EQ(cloud->frame_id, "reu1/lidar");
  ASSERT_EQ(cloud->cloud_in_sensor.xyz.cols(), 6);
  ASSERT_TRUE(cloud->cloud_in_sensor.has_rgb());
  ASSERT_EQ(cloud->intensity.size(), 6u);
  for (int r = 0, i = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c, ++i) {
      EXPECT_EQ(cloud->cloud_in_sensor.xyz.col(i), Eigen::Vector3f(c, r, 0.5f * c))
          << "point " << i;
      EXPECT_EQ(cloud->cloud_in_sensor.rgb.col(i).cast<int>(), Eigen::Vector3i(r, c, 7))
          << "point " << i;
      EXPECT_EQ(cloud->intensity[i], 100.0f + c);
    }
  }
  EXPECT_EQ(cloud->non_finite_dropped, 0);
}

TEST(Ros2CloudIn, LeavesOutAndCountsNonFinitePoints) {
  auto msg = OddLayoutCloud(1, 4);
  Store(&msg, 32 * 1 + 8, std::numeric_limits<double>::quiet_NaN());  // x of point 1
  Store(&msg, 32 * 3 + 20, std::numeric_limits<float>::infinity());   // y of point 3
  const auto cloud = FromRos2(msg, {});
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->non_finite_dropped, 2);
  ASSERT_EQ(cloud->cloud_in_sensor.xyz.cols(), 2);
  EXPECT_EQ(cloud->cloud_in_sensor.xyz.col(1).x(), 2.0f);
  EXPECT_EQ(cloud->intensity, (std::vector<float>{100.0f, 102.0f}));
}

TEST(Ros2CloudIn, RgbAsPackedFloatAndNoColourOrIntensity) {
  StampedCloud plain;
  plain.frame_id = "s";
  plain.cloud_in_sensor.xyz = Eigen::Matrix3Xf::Random(3, 5);
  const auto xyz_only = FromRos2(ToRos2(plain), {});
  ASSERT_TRUE(xyz_only.ok()) << xyz_only.status().ToString();
  EXPECT_FALSE(xyz_only->cloud_in_sensor.has_rgb());
  EXPECT_TRUE(xyz_only->intensity.empty());
  EXPECT_EQ(xyz_only->cloud_in_sensor.xyz, plain.cloud_in_sensor.xyz);
}

TEST(Ros2CloudOut, RoundTripsColourIntensityAndStamp) {
  StampedCloud plain;
  plain.stamp_s = 1712345678.123456;
  plain.frame_id = "reu2/camera";
  plain.cloud_in_sensor.xyz = Eigen::Matrix3Xf::Random(3, 50);
  plain.cloud_in_sensor.rgb =
      (Eigen::Matrix3Xf::Random(3, 50).array().abs() * 255).cast<std::uint8_t>();
  plain.intensity.assign(50, 0.0f);
  for (int i = 0; i < 50; ++i) plain.intensity[i] = 0.5f * i;
  const sensor_msgs::msg::PointCloud2 msg = ToRos2(plain);
  EXPECT_EQ(msg.point_step(), 20u);
  EXPECT_EQ(msg.fields()[3].name(), "rgb");
  EXPECT_EQ(msg.fields()[3].datatype(), pf::FLOAT32);  // PCL's packed-float convention
  const auto back = FromRos2(msg, {});
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_NEAR(back->stamp_s, plain.stamp_s, 1e-6);
  EXPECT_EQ(back->cloud_in_sensor.xyz, plain.cloud_in_sensor.xyz);
  EXPECT_EQ(back->cloud_in_sensor.rgb, plain.cloud_in_sensor.rgb);
  EXPECT_EQ(back->intensity, plain.intensity);
}

// Each malformed cloud is refused with its reason's name first.
struct BadCloud {
  const char* reason;
  void (*spoil)(sensor_msgs::msg::PointCloud2*);
};

class Ros2CloudRejects : public ::testing::TestWithParam<BadCloud> {};

TEST_P(Ros2CloudRejects, WithTheNamedReason) {
  auto msg = OddLayoutCloud(2, 3);
  ASSERT_TRUE(FromRos2(msg, {}).ok());
  GetParam().spoil(&msg);
  Ros2InputOptions options;
  options.max_points = 100;
  options.cloud_frame = "reu1/lidar";
  const auto cloud = FromRos2(msg, options);
  ASSERT_FALSE(cloud.ok());
  EXPECT_THAT(cloud.status().message(), StartsWith(std::string(GetParam().reason) + ": "));
}

INSTANTIATE_TEST_SUITE_P(
    EveryReason, Ros2CloudRejects,
    ::testing::Values(
        BadCloud{"invalid_stamp", [](auto* m) { m->header().stamp().nanosec(1000000000u); }},
        BadCloud{"unknown_frame", [](auto* m) { m->header().frame_id("reu2/lidar"); }},
        BadCloud{"unknown_frame", [](auto* m) { m->header().frame_id(""); }},
        BadCloud{"empty_cloud",
                 [](auto* m) {
                   m->width(0);
                   m->row_step(8);
                   m->data().resize(16);
                 }},
        BadCloud{"too_many_points", [](auto* m) { m->height(1000); }},
        BadCloud{"big_endian", [](auto* m) { m->is_bigendian(true); }},
        BadCloud{"unknown_datatype", [](auto* m) { m->fields()[2].datatype(9); }},
        BadCloud{"field_outside_point",
                 [](auto* m) {
                   m->point_step(24);
                   m->row_step(24 * 3 + 8);
                 }},
        BadCloud{"field_outside_point", [](auto* m) { m->fields()[1].count(4); }},
        BadCloud{"missing_xyz", [](auto* m) { m->fields()[3].name("why"); }},
        BadCloud{"xyz_not_float", [](auto* m) { m->fields()[3].datatype(pf::INT32); }},
        BadCloud{"row_step_too_small",
                 [](auto* m) {
                   m->row_step(95);
                   m->data().resize(190);
                 }},
        BadCloud{"data_length_mismatch", [](auto* m) { m->data().pop_back(); }},
        BadCloud{"data_length_mismatch", [](auto* m) { m->height(3); }},
        BadCloud{"no_finite_points",
                 [](auto* m) {
                   for (std::uint32_t r = 0; r < 2; ++r)
                     for (std::uint32_t c = 0; c < 3; ++c)
                       Store(m, r * m->row_step() + c * 32, std::nan(""));
                 }}),
    [](const ::testing::TestParamInfo<BadCloud>& info) {
      return std::string(info.param.reason) + "_" + std::to_string(info.index);
    });

nav_msgs::msg::Odometry OdometryMsg(double qw) {
  OdometrySample plain{12.5, "reu1/odom", "reu1/base_link",
                       Pose3(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), Eigen::Vector3d(1, -2, 3))};
  auto msg = ToRos2(plain);
  msg.pose().pose().orientation().w(qw);
  return msg;
}

TEST(Ros2OdometryIn, ReadsThePoseAndNormalisesANearlyUnitQuaternion) {
  Ros2InputOptions options;
  options.odom_frame = "reu1/odom";
  options.body_frame = "reu1/base_link";
  const auto odom = FromRos2(OdometryMsg(0.5004), options);
  ASSERT_TRUE(odom.ok()) << odom.status().ToString();
  EXPECT_DOUBLE_EQ(odom->stamp_s, 12.5);
  EXPECT_EQ(odom->odom_frame, "reu1/odom");
  EXPECT_EQ(odom->body_frame, "reu1/base_link");
  EXPECT_EQ(odom->T_odom_body.translation, Eigen::Vector3d(1, -2, 3));
  EXPECT_NEAR(odom->T_odom_body.rotation.norm(), 1.0, 1e-12);
  EXPECT_NEAR(odom->T_odom_body.rotation.angularDistance(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5)),
              0.0, 1e-3);
}

TEST(Ros2OdometryIn, RefusesNaNNonUnitQuaternionsUnknownFramesAndBadStamps) {
  Ros2InputOptions options;
  options.odom_frame = "reu1/odom";
  auto reason = [&](const nav_msgs::msg::Odometry& m) {
    const auto odom = FromRos2(m, options);
    return odom.ok() ? std::string("accepted") : odom.status().message();
  };
  EXPECT_THAT(reason(OdometryMsg(std::nan(""))), StartsWith("non_finite_pose: "));
  auto nan_position = OdometryMsg(0.5);
  nan_position.pose().pose().position().y(std::numeric_limits<double>::infinity());
  EXPECT_THAT(reason(nan_position), StartsWith("non_finite_pose: "));
  EXPECT_THAT(reason(OdometryMsg(0.6)), StartsWith("non_unit_quaternion: "));
  EXPECT_THAT(reason(OdometryMsg(0.0)), StartsWith("non_unit_quaternion: "));
  auto other_frame = OdometryMsg(0.5);
  other_frame.header().frame_id("reu2/odom");
  EXPECT_THAT(reason(other_frame), StartsWith("unknown_frame: "));
  auto no_child = OdometryMsg(0.5);
  no_child.child_frame_id("");
  EXPECT_THAT(reason(no_child),
              ::testing::AllOf(StartsWith("unknown_frame: "), HasSubstr("child_frame_id")));
  auto bad_stamp = OdometryMsg(0.5);
  bad_stamp.header().stamp().nanosec(2000000000u);
  EXPECT_THAT(reason(bad_stamp), StartsWith("invalid_stamp: "));
}

// A detection by reu1 of reu2: a covariance with a distinct variance per axis and
// translation-rotation coupling, so a transposed or reordered block would not read back.
DetectionSample Detection() {
  Matrix6d covariance = Matrix6d::Zero();
  covariance.diagonal() << 0.01, 0.02, 0.03, 0.004, 0.005, 0.006;
  covariance(0, 5) = covariance(5, 0) = 0.001;
  covariance(1, 3) = covariance(3, 1) = -0.0005;
  return {1700000000.5, "reu1", "reu2",
          Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())),
                Eigen::Vector3d(5, -1, 0.2)),
          covariance};
}

TEST(Ros2DetectionOut, NamesTheTargetAndWritesTheCovarianceRowMajorInRosOrder) {
  const DetectionSample plain = Detection();
  const geometry_msgs::msg::PoseWithCovarianceStamped msg = ToRos2(plain);
  EXPECT_EQ(msg.header().frame_id(), "reu2");
  EXPECT_EQ(msg.header().stamp().sec(), 1700000000);
  EXPECT_EQ(msg.header().stamp().nanosec(), 500000000u);
  EXPECT_EQ(msg.pose().pose().position().x(), 5.0);
  EXPECT_EQ(msg.pose().pose().orientation().w(), plain.T_observer_target.rotation.w());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(msg.pose().covariance()[7 * i], plain.covariance(i, i));
  EXPECT_EQ(msg.pose().covariance()[0 * 6 + 5], 0.001);  // x with rotation about z
  EXPECT_EQ(msg.pose().covariance()[1 * 6 + 3], -0.0005);
}

TEST(Ros2DetectionIn, RoundTripsWithTheObserverFromTheTopic) {
  const DetectionSample plain = Detection();
  const auto back = FromRos2(ToRos2(plain), "reu1", {});
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_NEAR(back->stamp_s, plain.stamp_s, 1e-9);
  EXPECT_EQ(back->observer, "reu1");
  EXPECT_EQ(back->target, "reu2");
  EXPECT_EQ(back->T_observer_target.translation, plain.T_observer_target.translation);
  EXPECT_NEAR(back->T_observer_target.rotation.angularDistance(plain.T_observer_target.rotation),
              0.0, 1e-12);
  EXPECT_EQ(back->covariance, plain.covariance);
}

TEST(Ros2DetectionIn, SymmetrisesACovarianceAsymmetricOnlyByRounding) {
  auto msg = ToRos2(Detection());
  msg.pose().covariance()[1] = 1e-13;  // (0, 1); (1, 0) stays 0
  const auto detection = FromRos2(msg, "reu1", {});
  ASSERT_TRUE(detection.ok()) << detection.status().ToString();
  EXPECT_EQ(detection->covariance(0, 1), detection->covariance(1, 0));
}

// Each malformed detection is refused with its reason's name first.
struct BadDetection {
  const char* reason;
  void (*spoil)(geometry_msgs::msg::PoseWithCovarianceStamped*);
};

class Ros2DetectionRejects : public ::testing::TestWithParam<BadDetection> {};

TEST_P(Ros2DetectionRejects, WithTheNamedReason) {
  auto msg = ToRos2(Detection());
  GetParam().spoil(&msg);
  const auto detection = FromRos2(msg, "reu1", {});
  ASSERT_FALSE(detection.ok());
  EXPECT_THAT(detection.status().message(), StartsWith(std::string(GetParam().reason) + ": "));
}

INSTANTIATE_TEST_SUITE_P(
    EveryReason, Ros2DetectionRejects,
    ::testing::Values(
        BadDetection{"invalid_stamp", [](auto* m) { m->header().stamp().nanosec(1000000000u); }},
        BadDetection{"unknown_frame", [](auto* m) { m->header().frame_id(""); }},
        BadDetection{"unknown_frame", [](auto* m) { m->header().frame_id("reu2/base_link"); }},
        BadDetection{"unknown_frame", [](auto* m) { m->header().frame_id("2reu"); }},
        BadDetection{"unknown_frame", [](auto* m) { m->header().frame_id("reu1"); }},  // itself
        BadDetection{"non_finite_pose", [](auto* m) { m->pose().pose().position().z(NAN); }},
        BadDetection{"non_finite_pose",
                     [](auto* m) { m->pose().pose().orientation().x(INFINITY); }},
        BadDetection{"non_unit_quaternion", [](auto* m) { m->pose().pose().orientation().w(3.0); }},
        BadDetection{"indefinite_covariance", [](auto* m) { m->pose().covariance()[14] = NAN; }},
        BadDetection{"indefinite_covariance",
                     [](auto* m) { m->pose().covariance()[6 * 2 + 4] = 0.001; }},  // asymmetric
        BadDetection{"indefinite_covariance", [](auto* m) { m->pose().covariance()[7 * 3] = -1; }},
        BadDetection{"indefinite_covariance",
                     [](auto* m) {
                       // Symmetric, every variance positive, yet x and y correlated beyond 1:
                       // an eigenvalue below zero.
                       m->pose().covariance()[1] = m->pose().covariance()[6] = 0.5;
                     }},
        BadDetection{"indefinite_covariance", [](auto* m) { m->pose().covariance().fill(0.0); }}),
    [](const ::testing::TestParamInfo<BadDetection>& info) {
      return std::string(info.param.reason) + "_" + std::to_string(info.index);
    });

TEST(Ros2TransformIn, ReadsAndChecksOneTransformOfATfMessage) {
  const Pose3 T(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())), {0.3, 0, 1});
  auto msg = ToRos2({FrameTransform{4.0, "reu1/base_link", "reu1/lidar", T}}).transforms()[0];
  const auto transform = FromRos2(msg, Ros2InputOptions{});
  ASSERT_TRUE(transform.ok()) << transform.status().ToString();
  EXPECT_EQ(transform->parent_frame, "reu1/base_link");
  EXPECT_EQ(transform->child_frame, "reu1/lidar");
  EXPECT_DOUBLE_EQ(transform->stamp_s, 4.0);
  EXPECT_EQ(transform->T_parent_child.translation, T.translation);
  EXPECT_NEAR(transform->T_parent_child.rotation.angularDistance(T.rotation), 0.0, 1e-12);

  auto reason = [](const geometry_msgs::msg::TransformStamped& m) {
    const auto t = FromRos2(m, Ros2InputOptions{});
    return t.ok() ? std::string("accepted") : t.status().message();
  };
  auto no_child = msg;
  no_child.child_frame_id("");
  EXPECT_THAT(reason(no_child), StartsWith("unknown_frame: "));
  auto nan = msg;
  nan.transform().translation().y(NAN);
  EXPECT_THAT(reason(nan), StartsWith("non_finite_pose: "));
  auto long_q = msg;
  long_q.transform().rotation().w(2.0);
  EXPECT_THAT(reason(long_q), StartsWith("non_unit_quaternion: "));
  auto bad_stamp = msg;
  bad_stamp.header().stamp().nanosec(1500000000u);
  EXPECT_THAT(reason(bad_stamp), StartsWith("invalid_stamp: "));
}

TEST(Ros2Time, SplitsSecondsWithoutLosingACarry) {
  EXPECT_EQ(ToRos2Time(1.5).sec(), 1);
  EXPECT_EQ(ToRos2Time(1.5).nanosec(), 500000000u);
  EXPECT_EQ(ToRos2Time(1.9999999999).sec(), 2);  // rounds to the next second
  EXPECT_EQ(ToRos2Time(1.9999999999).nanosec(), 0u);
  EXPECT_EQ(ToRos2Time(-0.25).sec(), -1);  // ROS: sec may be negative, nanosec never
  EXPECT_EQ(ToRos2Time(-0.25).nanosec(), 750000000u);
  EXPECT_NEAR(*FromRos2Time(ToRos2Time(1712345678.000123)), 1712345678.000123, 1e-6);
}

TEST(Ros2PathAndTf, CarryEveryPoseWithItsStampAndFrames) {
  const Pose3 T(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(4, 5, 6));
  const nav_msgs::msg::Path path = ToRos2(StampedPath{9.0, "map", {{7.0, Pose3()}, {8.0, T}}});
  EXPECT_EQ(path.header().frame_id(), "map");
  ASSERT_EQ(path.poses().size(), 2u);
  EXPECT_EQ(path.poses()[1].header().stamp().sec(), 8);
  EXPECT_EQ(path.poses()[1].header().frame_id(), "map");
  EXPECT_EQ(path.poses()[1].pose().position().y(), 5.0);
  EXPECT_EQ(path.poses()[1].pose().orientation().z(), T.rotation.z());
  EXPECT_EQ(path.poses()[0].pose().orientation().w(), 1.0);

  const tf2_msgs::msg::TFMessage tf =
      ToRos2({FrameTransform{3.0, "reu1/base_link", "reu1/lidar", T}});
  ASSERT_EQ(tf.transforms().size(), 1u);
  EXPECT_EQ(tf.transforms()[0].header().frame_id(), "reu1/base_link");
  EXPECT_EQ(tf.transforms()[0].child_frame_id(), "reu1/lidar");
  EXPECT_EQ(tf.transforms()[0].transform().translation().z(), 6.0);
  EXPECT_EQ(tf.transforms()[0].transform().rotation().w(), T.rotation.w());
}

}  // namespace
}  // namespace cmap::peers::ros2
