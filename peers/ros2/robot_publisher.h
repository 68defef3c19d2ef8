// RobotPublisher: one robot's sensor topics written as ROS 2 would (docs/ROS2.md):
// rt/<robot>/points (sensor_msgs/PointCloud2), rt/<robot>/odom (nav_msgs/Odometry), both
// reliable and volatile (rviz2's defaults; keep-last 100, topics.h), rt/<robot>/detections
// (geometry_msgs/PoseWithCovarianceStamped, reliable, volatile, keep-last 50) and
// rt/tf_static (tf2_msgs/TFMessage, transient local). What `cmap replay` publishes a recording
// with; any ROS 2 node (rviz2, ros2 topic echo) on the same DDS domain receives it.
//
// Owns its DDS participant (named "cmap-replay/<robot>"). Writes are asynchronous (large
// clouds are fragmented off the caller's thread); Flush() waits until readers have them.
// Not thread-safe: one thread calls every method.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "peers/ros2/ros2_data.h"
#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {

struct RobotPublisherStats {
  std::int64_t clouds = 0;
  std::int64_t odometry = 0;
  std::int64_t detections = 0;
  std::int64_t transforms = 0;
};

class RobotPublisher {
 public:
  // Fails when `robot` is not a ROS namespace (topics.h), the domain is out of range, or
  // Fast DDS cannot create the participant, a topic or a writer.
  static StatusOr<std::unique_ptr<RobotPublisher>> Create(const std::string& robot,
                                                          const Ros2DdsOptions& options);
  ~RobotPublisher();
  RobotPublisher(const RobotPublisher&) = delete;
  RobotPublisher& operator=(const RobotPublisher&) = delete;

  // Each fails (INTERNAL) only when Fast DDS refuses the write.
  Status PublishCloud(const StampedCloud& cloud);
  Status PublishOdometry(const OdometrySample& odometry);
  // detection.observer is not on the wire: the topic's namespace (this robot) says it.
  Status PublishDetection(const DetectionSample& detection);
  Status PublishStaticTransforms(const std::vector<FrameTransform>& transforms);

  // Waits up to `timeout_s` until the points and the odometry topic each have at least
  // `readers` matched readers; false on timeout. Not the detections topic: a recording
  // without detections still plays to a reader that does not take them.
  bool WaitForSubscribers(int readers, double timeout_s);
  // Likewise for the detections topic, for a caller that must not lose the first detection.
  bool WaitForDetectionSubscribers(int readers, double timeout_s);
  // Waits up to `timeout_s` until matched readers acknowledged every sample; false on timeout.
  bool Flush(double timeout_s);

  const RobotPublisherStats& stats() const { return stats_; }

 private:
  struct Impl;
  explicit RobotPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  RobotPublisherStats stats_;
};

}  // namespace cmap::peers::ros2
