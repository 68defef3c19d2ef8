// A CMAP robot written as a ROS 1 bag, as a ROS 1 robot records it, every stamp epoch_s
// later (the simulator's clock starts at 0, a robot's at UNIX time): what the bag import
// is tested and benchmarked on (`cmap bench import`). Written with Debian's rosbag writer.
//
//   /points      PointCloud2, x y z float32 and a fourth float32: packed rgb for a coloured
//                scan, else an intensity
//   /odom        nav_msgs/Odometry, frame_id odom_frame, child_frame_id body_frame
//   /groundtruth geometry_msgs/PoseStamped in "world" (when the robot has ground truth)
//   /detections  PoseWithCovarianceStamped, frame_id "<target>/base_link"
//   /tf_static   body_frame -> sensor frame (T_body_sensor)
//
// Fails with INVALID_ARGUMENT for a robot without scans or odometry, IO_ERROR when a scan
// cannot be read or the bag written, FAILED_PRECONDITION in a build without ROS 1.
#pragma once

#include <string>

#include "common/status.h"
#include "io/dataset.h"

namespace cmap {

Status WriteRobotRosbag(const RobotDataset& robot, const std::string& path, double epoch_s);

}  // namespace cmap
