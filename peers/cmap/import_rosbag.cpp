// `cmap import rosbag`: one robot of a ROS 1 bag appended to a CMAP dataset
// (io/rosbag_import.h; docs/DATASET.md, "ROS 1 bags"). Progress goes to stderr, the
// summary to stdout.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "cmap/commands.h"
#include "io/rosbag_import.h"

namespace cmap::cli {
namespace {

struct ImportRosbagArgs {
  std::string bag;
  std::string out;
  std::string T_body_sensor;  // "x y z qx qy qz qw", empty: from /tf_static only
  int id = -1;                // < 0: the next free id
  RosbagImportOptions options;
};

// "x y z qx qy qz qw" (metres, unit quaternion) as a pose; false when it is not 7 numbers.
bool ParsePose(const std::string& text, Pose3* pose) {
  std::istringstream in(text);
  double v[7];
  for (double& x : v)
    if (!(in >> x)) return false;
  std::string rest;
  if (in >> rest) return false;
  *pose = Pose3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2]));
  return true;
}

void PrintProgress(const RosbagImportProgress& p) {
  const double percent = p.messages_total ? 100.0 * double(p.messages_read) / double(p.messages_total) : 100.0;
  std::cerr << fmt::format("cmap import rosbag: {:3.0f} % ({} of {} messages)\n", percent, p.messages_read,
                           p.messages_total);
}

int RunImportRosbag(ImportRosbagArgs& args) {
  if (!args.T_body_sensor.empty()) {
    Pose3 T;
    if (!ParsePose(args.T_body_sensor, &T)) {
      std::cerr << "cmap import rosbag: --T-body-sensor wants 7 numbers \"x y z qx qy qz qw\", got '"
                << args.T_body_sensor << "'\n";
      return 2;
    }
    args.options.T_body_sensor = T;
  }
  if (args.id >= 0) args.options.robot_id = args.id;
  auto summary = ImportRosbag(args.bag, args.out, args.options, PrintProgress);
  if (!summary.ok()) {
    std::cerr << "cmap import rosbag: " << summary.status().message() << "\n";
    return 1;
  }
  const RosbagImportSummary& s = *summary;
  std::cout << fmt::format(
      "{} robot '{}' (id {}) in {}: {} {} scans ({} points, {} non-finite dropped), {} odometry poses, "
      "{} ground-truth poses, {} detections; T_body_sensor from {}\n",
      s.created_dataset ? "created dataset with" : "appended", args.options.robot_name, s.robot_id, s.robot_dir,
      s.num_scans, s.scans_have_rgb ? "xyzrgb" : "xyz", s.points_written, s.nonfinite_points_dropped,
      s.num_odometry, s.num_groundtruth, s.num_detections, s.T_body_sensor_source);
  return 0;
}

}  // namespace

void RegisterImportRosbagCommand(CLI::App& import, int& exit_code) {
  auto args = std::make_shared<ImportRosbagArgs>();
  CLI::App* cmd = import.add_subcommand("rosbag", "Append one robot of a ROS 1 bag to a CMAP dataset");
  RosbagImportOptions& o = args->options;
  cmd->add_option("bag", args->bag, "The ROS 1 bag (.bag)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", o.robot_name, "The robot's name (and folder) in the dataset")->required();
  cmd->add_option("--points", o.points_topic, "sensor_msgs/PointCloud2 topic")->required();
  cmd->add_option("--odom", o.odometry_topic, "nav_msgs/Odometry or geometry_msgs/PoseStamped topic")
      ->required();
  cmd->add_option("--groundtruth", o.groundtruth_topic, "Ground-truth topic (Odometry or PoseStamped)");
  cmd->add_option("--detections", o.detections_topic,
                  "geometry_msgs/PoseWithCovarianceStamped topic; frame_id names the robot seen");
  cmd->add_option("--id", args->id, "Robot id (default: one more than the largest in the dataset)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--T-body-sensor", args->T_body_sensor,
                  "\"x y z qx qy qz qw\": the sensor extrinsic when /tf_static does not give it");
  cmd->add_option("--tf-static", o.tf_static_topic, "Static transforms topic")->capture_default_str();
  cmd->add_option("--platform", o.platform, "Free text for dataset.yaml")->capture_default_str();
  cmd->add_option("--out", args->out, "The dataset folder (created when missing or empty)")->required();
  cmd->callback([args, &exit_code] { exit_code = RunImportRosbag(*args); });
}

}  // namespace cmap::cli
