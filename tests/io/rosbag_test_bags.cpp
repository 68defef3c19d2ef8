#include "rosbag_test_bags.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>
#include <limits>
#include <stdexcept>

namespace cmap::testing {
namespace {

geometry_msgs::Pose ToMsg(const Pose3& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation.x(), p.position.y = T.translation.y(), p.position.z = T.translation.z();
  p.orientation.x = T.rotation.x(), p.orientation.y = T.rotation.y();
  p.orientation.z = T.rotation.z(), p.orientation.w = T.rotation.w();
  return p;
}

std_msgs::Header Header(double stamp_s, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = ros::Time(stamp_s);
  h.frame_id = frame;
  return h;
}

sensor_msgs::PointField Field(const std::string& name, uint32_t offset, uint8_t datatype) {
  sensor_msgs::PointField f;
  f.name = name, f.offset = offset, f.datatype = datatype, f.count = 1;
  return f;
}

// A scan as a ROS driver publishes it: x y z float32 and a fourth float32, the packed colour
// for a coloured scan, else a lidar's intensity.
sensor_msgs::PointCloud2 ToCloud(const ScanCloud& scan, double stamp_s, const std::string& frame) {
  using F = sensor_msgs::PointField;
  sensor_msgs::PointCloud2 c;
  c.header = Header(stamp_s, frame);
  c.height = 1, c.width = static_cast<uint32_t>(scan.xyz.cols());
  c.fields = {Field("x", 0, F::FLOAT32), Field("y", 4, F::FLOAT32), Field("z", 8, F::FLOAT32),
              Field(scan.has_rgb() ? "rgb" : "intensity", 12, F::FLOAT32)};
  c.point_step = 16, c.row_step = 16 * c.width;
  c.data.resize(c.row_step);
  for (uint32_t i = 0; i < c.width; ++i) {
    uint8_t* record = c.data.data() + 16 * i;
    std::memcpy(record, scan.xyz.col(i).data(), 12);
    uint32_t fourth = 7;  // intensity bits, ignored by the importer
    if (scan.has_rgb()) fourth = (uint32_t{scan.rgb(0, i)} << 16) | (uint32_t{scan.rgb(1, i)} << 8) | scan.rgb(2, i);
    std::memcpy(record + 12, &fourth, 4);
  }
  return c;
}

tf2_msgs::TFMessage StaticTransform(const std::string& parent, const std::string& child, const Pose3& T,
                                    double stamp_s) {
  geometry_msgs::TransformStamped t;
  t.header = Header(stamp_s, parent);
  t.child_frame_id = child;
  const geometry_msgs::Pose p = ToMsg(T);
  t.transform.translation.x = p.position.x, t.transform.translation.y = p.position.y;
  t.transform.translation.z = p.position.z;
  t.transform.rotation = p.orientation;
  tf2_msgs::TFMessage msg;
  msg.transforms.push_back(t);
  return msg;
}

}  // namespace

void WriteRobotBag(const RobotDataset& robot, const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double t0 = kBagEpochS + std::min(robot.scan_stamps.front(), robot.odometry.front().stamp_s);
  bag.write("/tf_static", ros::Time(t0),
            StaticTransform(robot.body_frame, robot.sensor.frame, robot.sensor.T_body_sensor, t0));
  for (const StampedPose& p : robot.odometry) {
    nav_msgs::Odometry o;
    o.header = Header(kBagEpochS + p.stamp_s, robot.odom_frame);
    o.child_frame_id = robot.body_frame;
    o.pose.pose = ToMsg(p.T_world_body);
    bag.write("/odom", o.header.stamp, o);
  }
  for (const StampedPose& p : robot.groundtruth) {
    geometry_msgs::PoseStamped g;
    g.header = Header(kBagEpochS + p.stamp_s, "world");
    g.pose = ToMsg(p.T_world_body);
    bag.write("/groundtruth", g.header.stamp, g);
  }
  for (const RobotDetection& d : robot.detections) {
    geometry_msgs::PoseWithCovarianceStamped m;
    m.header = Header(kBagEpochS + d.stamp_s, d.target + "/base_link");
    m.pose.pose = ToMsg(d.T_observer_target);
    for (int k = 0; k < 36; ++k) m.pose.covariance[k] = d.covariance(k / 6, k % 6);
    bag.write("/detections", m.header.stamp, m);
  }
  for (std::size_t i = 0; i < robot.scan_paths.size(); ++i) {
    auto scan = ReadScan(robot.scan_paths[i]);
    if (!scan.ok()) throw std::runtime_error(scan.status().ToString());
    const double stamp_s = kBagEpochS + robot.scan_stamps[i];
    bag.write("/points", ros::Time(stamp_s), ToCloud(*scan, stamp_s, robot.sensor.frame));
  }
}


namespace {

// A cloud of `points` with fields x y z as float64 and an intensity between them.
sensor_msgs::PointCloud2 Float64Cloud(const std::vector<Eigen::Vector3d>& points, double stamp_s) {
  using F = sensor_msgs::PointField;
  sensor_msgs::PointCloud2 c;
  c.header = Header(stamp_s, "rover/lidar");
  c.height = 2, c.width = static_cast<uint32_t>(points.size() / 2);
  c.fields = {Field("x", 0, F::FLOAT64), Field("intensity", 8, F::FLOAT32), Field("y", 12, F::FLOAT64),
              Field("z", 20, F::FLOAT64)};
  c.point_step = 28, c.row_step = 28 * c.width + 4;  // rows padded
  c.data.assign(c.row_step * c.height, 0);
  for (uint32_t i = 0; i < c.width * c.height; ++i) {
    uint8_t* record = c.data.data() + (i / c.width) * c.row_step + (i % c.width) * c.point_step;
    std::memcpy(record, &points[i].x(), 8);
    std::memcpy(record + 12, &points[i].y(), 8);
    std::memcpy(record + 20, &points[i].z(), 8);
  }
  return c;
}

sensor_msgs::PointCloud2 CloudWithoutZ(double stamp_s) {
  using F = sensor_msgs::PointField;
  sensor_msgs::PointCloud2 c;
  c.header = Header(stamp_s, "rover/lidar");
  c.height = 1, c.width = 1, c.point_step = 12, c.row_step = 12;
  c.fields = {Field("x", 0, F::FLOAT32), Field("y", 4, F::FLOAT32), Field("intensity", 8, F::FLOAT32)};
  c.data.assign(12, 0);
  return c;
}

}  // namespace

void WriteSmallBag(const std::string& path, const std::vector<double>& pose_stamps_s, bool with_tf_static,
                   SmallCloud cloud) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const Pose3 T_body_sensor(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1));
  if (with_tf_static) {
    bag.write("/tf_static", ros::Time(kBagEpochS),
              StaticTransform("rover/base_link", "rover/lidar", T_body_sensor, kBagEpochS));
  }
  for (std::size_t i = 0; i < pose_stamps_s.size(); ++i) {
    geometry_msgs::PoseStamped p;
    p.header = Header(kBagEpochS + pose_stamps_s[i], "rover/odom");
    p.pose = ToMsg(Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(double(i), 0, 0)));
    bag.write("/pose", ros::Time(kBagEpochS + 0.01 * double(i + 1)), p);  // received in this order
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 3; ++k) {
    const double stamp_s = kBagEpochS + 0.1 * k;
    bag.write("/cloud", ros::Time(stamp_s),
              cloud == SmallCloud::kWithoutZ
                  ? CloudWithoutZ(stamp_s)
                  : Float64Cloud({{1, 2, 3}, {nan, 0, 0}, {4, 5, 6}, {7, 8, 9}}, stamp_s));
  }
}

}  // namespace cmap::testing
