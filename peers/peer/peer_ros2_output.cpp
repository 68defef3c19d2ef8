#include "peers/peer/peer_ros2_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "graph/key.h"
#include "io/dataset.h"
#include "io/trajectory_interpolation.h"
#include "map/map_io.h"

namespace cmap::peers {

namespace {

// Whether `p` is the first point in its `voxel_m` cube among those already seen.
bool FirstInCube(const Eigen::Vector3f& p, double voxel_m, std::unordered_set<std::uint64_t>* seen) {
  const auto cell = [&](float v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / voxel_m)) & 0x1FFFFF);
  };
  return seen->insert(cell(p.x()) | cell(p.y()) << 21 | cell(p.z()) << 42).second;
}

ros2::StampedCloud FromColumns(const std::vector<Eigen::Vector3f>& points,
                               const std::vector<map::Rgb>& colours, double stamp_s) {
  ros2::StampedCloud out;
  out.stamp_s = stamp_s;
  out.frame_id = ros2::kMapFrame;
  out.cloud_in_sensor.xyz.resize(3, static_cast<Eigen::Index>(points.size()));
  out.cloud_in_sensor.rgb.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    out.cloud_in_sensor.xyz.col(c) = points[i];
    out.cloud_in_sensor.rgb.col(c) << colours[i][0], colours[i][1], colours[i][2];
  }
  return out;
}

ros2::StampedCloud ElevationCloud(const map::ElevationGrid& grid, double voxel_m, double stamp_s) {
  const int step = std::max(1, static_cast<int>(std::lround(voxel_m / grid.cell_size_m)));
  float low = std::numeric_limits<float>::infinity(), high = -low;
  for (int ix = 0; ix < grid.size_x(); ++ix) {
    for (int iy = 0; iy < grid.size_y(); ++iy) {
      if (!grid.observed(ix, iy)) continue;
      low = std::min(low, grid.height_m(ix, iy));
      high = std::max(high, grid.height_m(ix, iy));
    }
  }
  std::vector<Eigen::Vector3f> points;
  std::vector<map::Rgb> colours;
  for (int ix = 0; ix < grid.size_x(); ix += step) {
    for (int iy = 0; iy < grid.size_y(); iy += step) {
      if (!grid.observed(ix, iy)) continue;
      const Eigen::Vector2d xy = grid.CellCentre(ix, iy);
      const float h = grid.height_m(ix, iy);
      points.emplace_back(static_cast<float>(xy.x()), static_cast<float>(xy.y()), h);
      colours.push_back(map::HeightColour(high > low ? (h - low) / (high - low) : 0.5));
    }
  }
  return FromColumns(points, colours, stamp_s);
}

}  // namespace

TeamMapClouds MakeTeamMapClouds(const MapSnapshot& map, double voxel_m, double stamp_s) {
  const auto colours = map::CloudColours(map.cloud, map::CloudColouring::kByRobot);
  std::unordered_set<std::uint64_t> seen;
  std::vector<Eigen::Vector3f> points;
  std::vector<map::Rgb> kept_colours;
  for (int i = 0; i < map.cloud.size(); ++i) {
    const Eigen::Vector3f p = map.cloud.points_in_world.col(i);
    if (!FirstInCube(p, voxel_m, &seen)) continue;
    points.push_back(p);
    kept_colours.push_back({colours(0, i), colours(1, i), colours(2, i)});
  }
  return {FromColumns(points, kept_colours, stamp_s), ElevationCloud(map.elevation, voxel_m, stamp_s)};
}

StatusOr<std::unique_ptr<PeerRos2Output>> PeerRos2Output::Create(const PeerConfig& config) {
  std::unique_ptr<PeerRos2Output> out(new PeerRos2Output());
  out->period_s_ = config.ros2.publish_period_s;
  out->map_voxel_m_ = config.ros2.map_voxel_m;
  out->self_ = config.robot_id;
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
    for (const RobotDataset& r : dataset->robots) out->names_[r.id] = r.name;
    if (!config.live.enabled) out->odometry_ = robot->odometry;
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
  if (!outputs.path.poses.empty()) CMAP_RETURN_IF_ERROR(publisher_->Publish(outputs));
  return PublishTeamPaths();
}

void PeerRos2Output::AddTeamTrajectory(const MapTrajectory& trajectory) {
  if (trajectory.robot == self_) return;
  const auto it = team_.find(trajectory.robot);
  if (it == team_.end() || trajectory.NewerThan(it->second)) team_[trajectory.robot] = trajectory;
}

// The other robots in the team's frame; one in a frame of its own would be
// drawn anywhere. Poses carry their recording stamps; a g2o team's, which
// have none, their key index.
Status PeerRos2Output::PublishTeamPaths() {
  for (const auto& [robot, t] : team_) {
    if (t.num_separators == 0 || t.T_team_keyframe.empty()) continue;
    ros2::StampedPath path;
    path.frame_id = ros2::kMapFrame;
    for (const auto& [key, pose] : t.T_team_keyframe) {
      const auto stamp = t.stamp_s.find(key);
      path.poses.push_back({stamp != t.stamp_s.end() ? stamp->second : double(KeyIndex(key)), pose});
    }
    path.stamp_s = path.poses.back().stamp_s;
    const auto name = names_.find(robot);
    CMAP_RETURN_IF_ERROR(
        publisher_->PublishTeamPath(name != names_.end() ? name->second : fmt::format("robot{}", robot), path));
  }
  return Status::Ok();
}

void PeerRos2Output::AddOdometry(const std::vector<StampedPose>& odometry) {
  odometry_.insert(odometry_.end(), odometry.begin(), odometry.end());
}

Status PeerRos2Output::PublishMap(const MapSnapshot& map, double stamp_s) {
  const TeamMapClouds clouds = MakeTeamMapClouds(map, map_voxel_m_, stamp_s);
  return publisher_->PublishMap(clouds.cloud, clouds.elevation);
}

}  // namespace cmap::peers
