#include "io/rosbag_write.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <fmt/format.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "io/rosbag_messages.h"

namespace cmap {
namespace {

using ros1::Field;
using ros1::Header;
using ros1::StaticTransform;
using ros1::ToMsg;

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

// Throws rosbag's exceptions or std::runtime_error; WriteRobotRosbag catches them.
void WriteBag(const RobotDataset& robot, const std::string& path, double epoch_s) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double t0 = epoch_s + std::min(robot.scan_stamps.front(), robot.odometry.front().stamp_s);
  bag.write("/tf_static", ros::Time(t0),
            StaticTransform(robot.body_frame, robot.sensor.frame, robot.sensor.T_body_sensor, t0));
  // Where the odometry frame lies in the ground truth's world, as a localisation system
  // publishes it: without it, a reader can only guess the start from the first poses.
  if (robot.T_world_odom && !robot.groundtruth.empty()) {
    bag.write("/tf_static", ros::Time(t0), StaticTransform("world", robot.odom_frame, *robot.T_world_odom, t0));
  }
  for (const StampedPose& p : robot.odometry) {
    nav_msgs::Odometry o;
    o.header = Header(epoch_s + p.stamp_s, robot.odom_frame);
    o.child_frame_id = robot.body_frame;
    o.pose.pose = ToMsg(p.T_world_body);
    bag.write("/odom", o.header.stamp, o);
  }
  for (const StampedPose& p : robot.groundtruth) {
    geometry_msgs::PoseStamped g;
    g.header = Header(epoch_s + p.stamp_s, "world");
    g.pose = ToMsg(p.T_world_body);
    bag.write("/groundtruth", g.header.stamp, g);
  }
  for (const RobotDetection& d : robot.detections) {
    geometry_msgs::PoseWithCovarianceStamped m;
    m.header = Header(epoch_s + d.stamp_s, d.target + "/base_link");
    m.pose.pose = ToMsg(d.T_observer_target);
    for (int k = 0; k < 36; ++k) m.pose.covariance[k] = d.covariance(k / 6, k % 6);
    bag.write("/detections", m.header.stamp, m);
  }
  for (std::size_t i = 0; i < robot.scan_paths.size(); ++i) {
    auto scan = ReadScan(robot.scan_paths[i]);
    if (!scan.ok()) throw std::runtime_error(scan.status().message());
    const double stamp_s = epoch_s + robot.scan_stamps[i];
    bag.write("/points", ros::Time(stamp_s), ToCloud(*scan, stamp_s, robot.sensor.frame));
  }
}

}  // namespace

Status WriteRobotRosbag(const RobotDataset& robot, const std::string& path, double epoch_s) {
  if (robot.scan_paths.empty() || robot.odometry.empty()) {
    return InvalidArgument(fmt::format("robot '{}' has no scans or no odometry to write", robot.name));
  }
  try {
    WriteBag(robot, path, epoch_s);
  } catch (const std::exception& e) {
    return IoError(fmt::format("cannot write {}: {}", path, e.what()));
  }
  return Status::Ok();
}

}  // namespace cmap
