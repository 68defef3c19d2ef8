// PeerRos2Output: a peer's estimate shown to ROS 2 (config `ros2:`, peer_config.h): every
// ros2.publish_period_s, the own optimised vertices as a nav_msgs/Path on rt/<name>/path
// (map frame, at the vertices' recording stamps, or their key index for a g2o team) and,
// with a recording, map -> <odom_frame> on rt/tf from the newest stamped vertex and the
// recording's odometry there (peers/ros2/peer_publisher.h); the other robots' trajectories
// in the team's frame; with ros2.map, the team map's clouds after each map write. Not
// thread-safe: the peer's loop calls it.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "common/status.h"
#include "graph/robot_subgraph.h"
#include "io/trajectory_io.h"
#include "peers/peer/peer_config.h"
#include "peers/dds/samples.h"
#include "peers/peer/peer_map.h"
#include "peers/ros2/peer_publisher.h"

namespace cmap::peers {

// The team map as ROS 2 clouds in the map frame, thinned to one point per
// `voxel_m` cube (the first in cloud order; at least the map's own voxels):
// the voxel centroids coloured by robot, and the observed elevation cells
// (one point per `voxel_m` square, at the cell's height) coloured by height.
struct TeamMapClouds {
  ros2::StampedCloud cloud;
  ros2::StampedCloud elevation;
};
TeamMapClouds MakeTeamMapClouds(const MapSnapshot& map, double voxel_m, double stamp_s);

class PeerRos2Output {
 public:
  // Joins config.dds's domain (and transports) as a ROS 2 publisher; with a recording,
  // reads its odometry (live: takes it from AddOdometry). Fails for a robot name that is not a ROS namespace, an unreadable
  // dataset or a robot it does not hold, or a DDS failure.
  static StatusOr<std::unique_ptr<PeerRos2Output>> Create(const PeerConfig& config);

  // Publishes when publish_period_s passed since the last time (`now_s`: the peer's clock).
  // `estimate` may hold other robots' poses; only those of `problem.inner` are published.
  Status MaybePublish(double now_s, const RobotSubgraph& problem,
                      const std::map<Key, Pose3>& estimate,
                      const std::map<Key, double>& vertex_stamps);

  // Another robot's trajectory (cmap/map_trajectories), kept when newer than the one held;
  // MaybePublish shows each one in the team's frame (num_separators > 0) on
  // rt/<robot>/team/<other>/path, stamped by key index (vertex stamps do not travel).
  void AddTeamTrajectory(const MapTrajectory& trajectory);
  // Live: the robot's odometry as it arrives (for map -> odom), in stamp order.
  void AddOdometry(const std::vector<StampedPose>& odometry);
  // With ros2.map: the team map's clouds (TeamMapClouds), stamped `stamp_s`.
  Status PublishMap(const MapSnapshot& map, double stamp_s);

  // The outputs for `estimate`, as MaybePublish writes them (for tests).
  ros2::PeerRos2Outputs Outputs(const RobotSubgraph& problem, const std::map<Key, Pose3>& estimate,
                                const std::map<Key, double>& vertex_stamps) const;

 private:
  PeerRos2Output() = default;
  Status PublishTeamPaths();
  std::unique_ptr<ros2::PeerPublisher> publisher_;
  double period_s_ = 1.0;
  Trajectory odometry_;  // T_odom_body of the recording (live: as it arrives); empty for a g2o team
  std::string odom_frame_;
  double last_publish_s_ = -1e9;
  double map_voxel_m_ = 0.5;
  RobotId self_ = 0;
  std::map<RobotId, std::string> names_;      // the dataset's robots; else "robot<id>"
  std::map<RobotId, MapTrajectory> team_;     // the newest of every other robot
};

}  // namespace cmap::peers
