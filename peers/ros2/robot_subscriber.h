// RobotSubscriber: one robot's live ROS 2 topics read into CMAP's plain types (docs/ROS2.md),
// the input of `cmap-peer --live`: rt/<robot>/points (sensor_msgs/PointCloud2),
// rt/<robot>/odom (nav_msgs/Odometry), rt/<robot>/detections
// (geometry_msgs/PoseWithCovarianceStamped) and rt/tf_static (tf2_msgs/TFMessage). What
// RobotPublisher writes, and what a ROS 2 driver with reliable sensor QoS writes, matches.
//
// Promises:
// - Nothing malformed gets in. Every message is checked by FromRos2 (conversions.h) on
//   Fast DDS's thread as it arrives; a refused one is counted by its reason and dropped,
//   and the next good one is taken as usual. A message whose stamp is not after the
//   newest accepted on its topic (per target robot for detections: one stamp may see
//   several) is refused as stamp_backwards: a restarted driver or a looped bag must not
//   rewind a trajectory.
// - Bounded memory whatever the publisher's rate: at most max_clouds, max_odometry and
//   max_detections samples wait between Take calls; past that the oldest waiting one is
//   dropped and counted (a live mapper wants the newest data, never a growing backlog).
// - Accepted samples come out of Take* in stamp order (oldest first), each once.
//
// Owns its DDS participant (named "cmap-live/<robot>"); the generated types stay inside.
// Thread-safe: every method may be called from any thread, concurrently with the
// listeners. Destruction stops the listeners before anything they use is freed.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "peers/ros2/ros2_data.h"
#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {

struct RobotSubscriberOptions {
  // ROS namespace: reads rt/<robot>/points, rt/<robot>/odom, rt/<robot>/detections and
  // rt/tf_static.
  std::string robot;
  // Frames the messages must agree with (empty: any). SensorExtrinsic needs body_frame and
  // cloud_frame both set.
  Ros2InputOptions input;
  // Samples held between Take calls, each >= 1; beyond them the oldest is dropped, counted.
  int max_clouds = 4;
  int max_odometry = 20000;
  int max_detections = 1000;
  // Points and odometry read best effort, so drivers publishing with ROS 2's SensorDataQoS
  // match (and reliable ones too, without retransmissions); default reliable.
  bool best_effort_sensors = false;
  Ros2DdsOptions dds;

  // INVALID_ARGUMENT naming the field: robot not a ROS namespace, a bound below 1.
  Status Validate() const;
};

struct RobotSubscriberStats {
  // Accepted (all that passed the checks, including those dropped later over a bound).
  std::int64_t clouds = 0;
  std::int64_t odometry = 0;
  std::int64_t detections = 0;
  // Accepted, then dropped unread because the bound was full.
  std::int64_t clouds_dropped = 0;
  std::int64_t odometry_dropped = 0;
  std::int64_t detections_dropped = 0;
  // Points with a non-finite coordinate left out of accepted clouds.
  std::int64_t non_finite_points = 0;
  // Refused messages by "<kind>/<reason>", kind one of points, odom, detections, tf_static,
  // reason a FromRos2 reason or stamp_backwards: "points/data_length_mismatch",
  // "odom/stamp_backwards", "detections/indefinite_covariance", ...
  std::map<std::string, std::int64_t> rejected;
  // By kind: the whole message of its first refusal ("unknown_frame: PointCloud2 in frame
  // 'velodyne', expected 'reu1/lidar'"), for one log line; the counts say how often.
  std::map<std::string, std::string> first_rejection;
  // The newest accepted stamps, -inf before the first.
  double newest_cloud_stamp_s = -std::numeric_limits<double>::infinity();
  double newest_odometry_stamp_s = -std::numeric_limits<double>::infinity();
};

class RobotSubscriber {
 public:
  // Fails (INVALID_ARGUMENT) for options that do not Validate or a domain outside 0..232,
  // (INTERNAL) when Fast DDS cannot create the participant, a topic or a reader. Readers:
  // reliable, keep-last, volatile (tf_static: transient local, so an extrinsic published
  // before this subscriber started still arrives).
  static StatusOr<std::unique_ptr<RobotSubscriber>> Create(const RobotSubscriberOptions& options);
  ~RobotSubscriber();
  RobotSubscriber(const RobotSubscriber&) = delete;
  RobotSubscriber& operator=(const RobotSubscriber&) = delete;

  // What arrived since the last call of each, oldest first (which is stamp order).
  std::vector<StampedCloud> TakeClouds();
  std::vector<OdometrySample> TakeOdometry();
  // Stamp order per target robot; by arrival across targets.
  std::vector<DetectionSample> TakeDetections();

  // T_body_sensor from rt/tf_static: the newest transform whose parent is input.body_frame
  // and child input.cloud_frame, once one has arrived; nullopt before (or when either
  // frame is empty). Other robots' transforms on the shared topic are skipped uncounted.
  std::optional<Pose3> SensorExtrinsic() const;

  RobotSubscriberStats stats() const;

  // Waits up to `timeout_s` until the points and the odometry topic each have a matched
  // writer (true), else false. Not detections: a robot may have no detector.
  bool WaitForPublishers(double timeout_s);
  // Likewise for the detections topic.
  bool WaitForDetectionsPublisher(double timeout_s);

 private:
  struct Impl;
  explicit RobotSubscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmap::peers::ros2
