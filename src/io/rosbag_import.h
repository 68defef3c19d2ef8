// Importing one robot of a ROS 1 bag into a CMAP dataset (docs/DATASET.md, "ROS 1 bags"):
// what `cmap import rosbag` runs. The bag is read with Debian's rosbag_storage; no ROS type
// appears here, so callers need neither ROS headers nor C++17.
//
// What is read, by topic (each stamp is its message's header.stamp in UNIX seconds):
//   points       sensor_msgs/PointCloud2 with float32 or float64 fields x, y, z and, when
//                present, rgb or rgba (packed 0x00RRGGBB in a float32 or uint32): clouds with
//                colour become xyzrgb scans of a stereo sensor, others xyz scans of a lidar
//                (intensity and other fields are dropped); points with a non-finite
//                coordinate are dropped. Scans stay in header.frame_id, the sensor frame.
//   odometry     nav_msgs/Odometry or geometry_msgs/PoseStamped: T_odom_body (frame_id is
//                the odometry frame; an Odometry's child_frame_id is the body frame).
//   groundtruth  the same types: T_world_body (optional; frame_id names the world frame).
//   detections   geometry_msgs/PoseWithCovarianceStamped (optional): T_observer_target of
//                the robot named by header.frame_id (up to its first '/', so "reu2" and
//                "reu2/base_link" both name reu2), covariance row-major in CMAP's
//                [translation; rotation] tangent order.
//   /tf_static   tf2_msgs/TFMessage: T_body_sensor, composed along the static transforms
//                from the cloud's frame up to the body frame; and T_world_odom when they
//                link the odometry frame to the ground truth's frame.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap {

struct RosbagImportOptions {
  std::string robot_name;  // required: the robot's name and folder in the dataset
  // Unique in the dataset; absent: one more than the largest id there (1 in a new dataset).
  std::optional<int> robot_id;
  std::string platform = "ROS 1 bag";
  std::string points_topic;       // required
  std::string odometry_topic;     // required
  std::string groundtruth_topic;  // empty: the robot has no ground truth
  std::string detections_topic;   // empty: no detections
  std::string tf_static_topic = "/tf_static";
  // T_body_sensor when the static transforms do not link the cloud's frame to the body
  // frame (or the bag has none); /tf_static wins when it has them.
  std::optional<Pose3> T_body_sensor;
  // How often progress is reported, as a fraction of the messages to read.
  double progress_step_fraction = 0.05;
};

struct RosbagImportProgress {
  uint64_t messages_read = 0;
  uint64_t messages_total = 0;  // of the topics read, in the whole bag
};

// Called on the importing thread, about every progress_step_fraction of the messages.
using RosbagProgressCallback = std::function<void(const RosbagImportProgress&)>;

struct RosbagImportSummary {
  std::string robot_dir;  // DATASET_DIR/<robot_name>
  int robot_id = 0;
  bool created_dataset = false;  // DATASET_DIR had no dataset.yaml
  int num_scans = 0;
  bool scans_have_rgb = false;  // stereo (xyzrgb) rather than lidar (xyz)
  int64_t points_written = 0;
  int64_t nonfinite_points_dropped = 0;
  int num_odometry = 0;
  int num_groundtruth = 0;
  int num_detections = 0;
  std::string T_body_sensor_source;  // the tf_static topic, or "options"
  // The tf_static topic when it links the odometry frame to the ground truth's frame (the
  // robot's T_world_odom); empty: not given, evaluation starts odometry at ground truth.
  std::string T_world_odom_source;
};

// Appends one robot read from the bag at `bag_path` to the dataset in `dataset_dir`, creating
// the dataset when the folder is missing or empty; its name is then the folder's name and its
// world frame the ground truth's frame_id ("world" without ground truth). Scans are written
// one by one as they are read; calib.yaml intrinsics are the defaults (a bag does not carry
// them) and rate_hz is the scans' mean rate.
//
// Fails, leaving the dataset as it was (the robot's folder is removed), with:
//   kInvalidArgument  options missing a required field; a topic absent from the bag or of
//                     a type not listed above (the message lists every topic with its
//                     type); a cloud without x, y or z (naming the fields it has), big-endian
//                     or smaller than its declared size; a non-finite or non-unit pose; stamps
//                     of a topic not strictly increasing (detections: decreasing), naming
//                     the topic and both stamps; a topic with no messages; no T_body_sensor
//                     in /tf_static nor in the options; colour in some clouds only.
//   kFailedPrecondition  the robot's name or id already in the dataset, its folder already
//                     there, a non-empty folder without dataset.yaml, or this build has no
//                     ROS 1 support.
//   kIoError          the bag cannot be opened or is truncated or corrupt (rosbag's
//                     message), or a dataset file cannot be written.
//   and whatever ReadDataset returns for a malformed existing dataset.
// Thread-safe for different dataset folders; not for two imports into the same one.
StatusOr<RosbagImportSummary> ImportRosbag(const std::string& bag_path,
                                           const std::string& dataset_dir,
                                           const RosbagImportOptions& options,
                                           const RosbagProgressCallback& progress = {});

}  // namespace cmap
