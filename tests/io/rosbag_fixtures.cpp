#include "rosbag_fixtures.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>
#include <limits>
#include <stdexcept>

#include "io/rosbag_messages.h"
#include "io/rosbag_write.h"

namespace cmap::testing {

using ros1::Field;
using ros1::Header;
using ros1::StaticTransform;
using ros1::ToMsg;

void WriteRobotBag(const RobotDataset& robot, const std::string& path) {
  const Status written = WriteRobotRosbag(robot, path, kBagEpochS);
  if (!written.ok()) throw std::runtime_error(written.ToString());
}

RosbagImportOptions ImportOptionsFor(const RobotDataset& robot) {
  RosbagImportOptions o;
  o.robot_name = robot.name;
  o.robot_id = robot.id;
  o.points_topic = "/points";
  o.odometry_topic = "/odom";
  o.groundtruth_topic = "/groundtruth";
  o.detections_topic = "/detections";
  return o;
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
