#include "peers/peer/peer_ros2_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "graph/key.h"
#include "io/dataset.h"
#include "io/trajectory_interpolation.h"

namespace cmap::peers {

StatusOr<std::unique_ptr<PeerRos2Output>> PeerRos2Output::Create(const PeerConfig& config) {
  std::unique_ptr<PeerRos2Output> out(new PeerRos2Output());
  out->period_s_ = config.ros2.publish_period_s;
  out->odom_frame_ = config.robot_name + "/odom";
  if (!config.dataset.empty()) {
    const StatusOr<Dataset> dataset = ReadDataset(config.dataset);
    if (!dataset.ok()) return dataset.status();
    const auto robot =
        std::find_if(dataset->robots.begin(), dataset->robots.end(),
                     [&](const RobotDataset& r) { return r.name == config.robot_name; });
    if (robot == dataset->robots.end()) {
      return NotFound(fmt::format("{} has no robot '{}'", config.dataset, config.robot_name));
    }
    out->odometry_ = robot->odometry;
    out->odom_frame_ = robot->odom_frame;
  }
  auto publisher = ros2::PeerPublisher::Create(config.robot_name,
                                               {config.dds.domain_id, config.dds.loopback_only});
  if (!publisher.ok()) return publisher.status();
  out->publisher_ = std::move(*publisher);
  return out;
}

ros2::PeerRos2Outputs PeerRos2Output::Outputs(const RobotSubgraph& problem,
                                              const std::map<Key, Pose3>& estimate,
                                              const std::map<Key, double>& vertex_stamps) const {
  ros2::PeerRos2Outputs out;
  out.path.frame_id = ros2::kMapFrame;
  for (const auto& [key, pose] : estimate) {
    if (!problem.inner.HasPose(key)) continue;
    const auto stamp = vertex_stamps.find(key);
    out.path.poses.push_back(
        {stamp != vertex_stamps.end() ? stamp->second : double(KeyIndex(key)), pose});
  }
  std::sort(out.path.poses.begin(), out.path.poses.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  if (out.path.poses.empty()) return out;
  out.path.stamp_s = out.path.poses.back().stamp_s;
  if (vertex_stamps.empty() || odometry_.empty()) return out;
  // With a recording every vertex has a stamp inside its odometry (front end).
  const StampedPose* newest_stamped = &out.path.poses.back();
  const StatusOr<Pose3> T_odom_body =
      PoseAt(odometry_, newest_stamped->stamp_s, std::numeric_limits<double>::infinity());
  if (T_odom_body.ok()) {
    out.T_map_odom = ros2::MapToOdom(newest_stamped->stamp_s, odom_frame_,
                                     newest_stamped->T_world_body, *T_odom_body);
  }
  return out;
}

Status PeerRos2Output::MaybePublish(double now_s, const RobotSubgraph& problem,
                                    const std::map<Key, Pose3>& estimate,
                                    const std::map<Key, double>& vertex_stamps) {
  if (now_s - last_publish_s_ < period_s_) return Status::Ok();
  last_publish_s_ = now_s;
  const ros2::PeerRos2Outputs outputs = Outputs(problem, estimate, vertex_stamps);
  if (outputs.path.poses.empty()) return Status::Ok();
  return publisher_->Publish(outputs);
}

}  // namespace cmap::peers
