#include "peers/ros2/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <thread>
#include <vector>

#include "common/clock.h"

namespace cmap::peers::ros2 {
namespace {

// One message to publish: odometry sample, detection or scan `index`. At one stamp, in
// this order: a reader then has the pose a scan or detection is taken at.
enum class EventKind { kOdometry, kDetection, kScan };
struct Event {
  double stamp_s;
  EventKind kind;
  std::size_t index;
};

std::vector<Event> EventsInStampOrder(const RobotDataset& robot) {
  std::vector<Event> events;
  events.reserve(robot.odometry.size() + robot.scan_stamps.size() + robot.detections.size());
  for (std::size_t i = 0; i < robot.odometry.size(); ++i)
    events.push_back({robot.odometry[i].stamp_s, EventKind::kOdometry, i});
  for (std::size_t i = 0; i < robot.scan_stamps.size(); ++i)
    events.push_back({robot.scan_stamps[i], EventKind::kScan, i});
  // A robot publishes what it saw, never another's observations.
  for (std::size_t i = 0; i < robot.detections.size(); ++i) {
    if (robot.detections[i].observer != robot.name) continue;
    events.push_back({robot.detections[i].stamp_s, EventKind::kDetection, i});
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.stamp_s < b.stamp_s || (a.stamp_s == b.stamp_s && a.kind < b.kind);
  });
  return events;
}

const RobotDataset* FindRobot(const Dataset& dataset, const std::string& name) {
  for (const RobotDataset& robot : dataset.robots) {
    if (robot.name == name) return &robot;
  }
  return nullptr;
}

// Sleeps until the event's time on the paced clock, or until `stop`.
bool WaitFor(double due_wall_s, const std::atomic<bool>* stop) {
  while (true) {
    if (stop && stop->load()) return false;
    const double left = due_wall_s - SteadySeconds();
    if (left <= 0.0) return true;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.05)));
  }
}

// `scan` without its points that have a non-finite coordinate (ToRos2 writes what it is
// given, and a scan file's NaN points are not a driver's to send); counts them in `*dropped`.
ScanCloud FinitePoints(ScanCloud scan, std::int64_t* dropped) {
  // |v| <= max is false for NaN and for infinities.
  const Eigen::Array<bool, 1, Eigen::Dynamic> finite =
      (scan.xyz.array().abs() <= std::numeric_limits<float>::max()).colwise().all();
  const Eigen::Index n_finite = finite.count();
  if (n_finite == scan.xyz.cols()) return scan;
  ScanCloud kept;
  kept.xyz.resize(3, n_finite);
  if (scan.has_rgb()) kept.rgb.resize(3, n_finite);
  for (Eigen::Index i = 0, n = 0; i < scan.xyz.cols(); ++i) {
    if (!finite(i)) continue;
    kept.xyz.col(n) = scan.xyz.col(i);
    if (kept.has_rgb()) kept.rgb.col(n) = scan.rgb.col(i);
    ++n;
  }
  *dropped += scan.xyz.cols() - n_finite;
  return kept;
}

Status PublishEvent(const RobotDataset& robot, const Event& event, RobotPublisher& publisher,
                    ReplaySummary* summary) {
  if (event.kind == EventKind::kOdometry) {
    const StampedPose& pose = robot.odometry[event.index];
    return publisher.PublishOdometry(
        {pose.stamp_s, robot.odom_frame, robot.body_frame, pose.T_world_body});
  }
  if (event.kind == EventKind::kDetection) {
    const RobotDetection& d = robot.detections[event.index];
    return publisher.PublishDetection(
        {d.stamp_s, d.observer, d.target, d.T_observer_target, d.covariance});
  }
  StatusOr<ScanCloud> scan = ReadScan(robot.scan_paths[event.index]);
  if (!scan.ok()) return scan.status();
  StampedCloud cloud;
  cloud.stamp_s = event.stamp_s;
  cloud.frame_id = robot.sensor.frame;
  cloud.cloud_in_sensor = FinitePoints(std::move(*scan), &summary->non_finite_points);
  return publisher.PublishCloud(cloud);
}

}  // namespace

StatusOr<ReplaySummary> Replay(const Dataset& dataset, const ReplayOptions& options,
                               const std::atomic<bool>* stop) {
  const RobotDataset* robot = FindRobot(dataset, options.robot);
  if (!robot) return NotFound(fmt::format("the dataset has no robot '{}'", options.robot));
  auto publisher = RobotPublisher::Create(robot->name, options.dds);
  if (!publisher.ok()) return publisher.status();
  ReplaySummary summary;
  const double start_wall_s = SteadySeconds();
  if (options.wait_for_subscribers_s > 0.0) {
    summary.subscribers_matched =
        (*publisher)->WaitForSubscribers(1, options.wait_for_subscribers_s);
  }
  CMAP_RETURN_IF_ERROR(
      (*publisher)
          ->PublishStaticTransforms(
              {{robot->scan_stamps.empty() ? 0.0 : robot->scan_stamps.front(), robot->body_frame,
                robot->sensor.frame, robot->sensor.T_body_sensor}}));
  const std::vector<Event> events = EventsInStampOrder(*robot);
  const double first_stamp_s = events.empty() ? 0.0 : events.front().stamp_s;
  const double paced_start_s = SteadySeconds();
  for (const Event& event : events) {
    const double due =
        options.rate > 0.0 ? paced_start_s + (event.stamp_s - first_stamp_s) / options.rate : 0.0;
    if (!WaitFor(due, stop)) {
      summary.stopped = true;
      break;
    }
    CMAP_RETURN_IF_ERROR(PublishEvent(*robot, event, **publisher, &summary));
  }
  (*publisher)->Flush(options.flush_s);
  summary.clouds = (*publisher)->stats().clouds;
  summary.odometry = (*publisher)->stats().odometry;
  summary.detections = (*publisher)->stats().detections;
  summary.wall_s = SteadySeconds() - start_wall_s;
  return summary;
}

}  // namespace cmap::peers::ros2
