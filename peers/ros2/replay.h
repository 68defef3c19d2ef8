// Replay: one robot of a CMAP recording (docs/DATASET.md) published as that robot's ROS 2
// drivers would publish it (RobotPublisher, docs/ROS2.md): every scan on rt/<robot>/points
// in its sensor frame, every odometry sample on rt/<robot>/odom (odom_frame ->
// body_frame), every detection it made on rt/<robot>/detections, and T_body_sensor once
// on rt/tf_static, each with its recorded stamp. The stand-in for a robot in live tests,
// and how a user plays a recording into rviz2.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "common/status.h"
#include "io/dataset.h"
#include "peers/ros2/robot_publisher.h"

namespace cmap::peers::ros2 {

struct ReplayOptions {
  std::string robot;  // a robot of the dataset, by name
  // Recording seconds per wall second: 1 real time, 10 ten times faster; <= 0 as fast as
  // the publisher goes (no pacing).
  double rate = 1.0;
  // Before the first message, wait this long for a reader on the points and odometry
  // topics (volatile topics reach only readers already matched); 0: do not wait.
  double wait_for_subscribers_s = 0.0;
  // After the last message, wait this long for readers to acknowledge everything.
  double flush_s = 2.0;
  Ros2DdsOptions dds;
};

struct ReplaySummary {
  std::int64_t clouds = 0;
  std::int64_t odometry = 0;
  std::int64_t detections = 0;
  std::int64_t non_finite_points = 0;  // left out of the clouds (a scan's NaN points)
  bool subscribers_matched = false;    // true when a reader was there before the first message
  bool stopped = false;                // `stop` was raised before the end
  double wall_s = 0.0;
};

// Publishes `options.robot` of `dataset` in stamp order (on one stamp: odometry, then
// detections, then the scan), paced by `options.rate` from the earliest stamp. Returns
// early, with stopped set, once `*stop` (may be null) becomes true. Fails for an unknown
// robot, a scan that cannot be read, or a RobotPublisher failure (naming it).
StatusOr<ReplaySummary> Replay(const Dataset& dataset, const ReplayOptions& options,
                               const std::atomic<bool>* stop);

}  // namespace cmap::peers::ros2
