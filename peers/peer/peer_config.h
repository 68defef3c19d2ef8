// PeerConfig: everything one cmap-peer process is told, from
// configs/peers/<robot>.yaml and the command line. One struct, defaults in
// one place (the consensus and DDS defaults are those of AgentOptions and
// DdsOptions), units in the field names.
//
// YAML layout: one mapping per section, keys named as the fields:
//   robot:     {id, name}
//   dds:       DdsOptions fields
//   data:      {g2o_folder, information: strict|repair} for a back-end-only
//              run, or {dataset, front_end} for a recording (docs/DATASET.md)
//              run through the front end (front_end: configs/mapping/*.yaml)
//   consensus: AgentOptions fields; mode: full|dgs, weights: information|unit,
//              loss: a RobustLoss ("none", "huber:1.5") for the local solves
//   loop:      {idle_sleep_s, startup_wait_s, persist_interval_s, status_interval_s,
//               team_matching_quiet_s, team_matching_timeout_s, playback_rate, online_epoch_s}
//   map:       PeerMapOptions fields (peer_map.h): {enabled, voxel_size_m,
//              scan_stride, elevation_cell_size_m, max_pending_chunks}
//   outliers:  {pcm: {enabled, probability, loop_closures, data},
//               robust: {kernel: none|huber|cauchy|gnc-tls, scale}} (peer_outliers.h);
//               robust sets stage 3's loss on separators and loop closures,
//               over consensus.loss (which sets every kind's)
//   ros2:      PeerRos2Options fields: {enabled, publish_period_s, map, map_voxel_m}
//   live:      PeerLiveOptions fields (peer_live_input.h): {enabled, max_clouds,
//              end_after_s, wait_for_data_s, extrinsic_from_tf, best_effort}; with a dataset,
//              whose dataset.yaml and calib.yaml give the team and the sensor
//   output:    {dir}
// A key nothing reads is an error naming the key and the file.
#pragma once

#include <string>

#include "common/status.h"
#include "consensus/agent.h"
#include "io/g2o_io.h"
#include "mapping/robot_front_end.h"
#include "peers/dds/dds_options.h"
#include "peers/peer/peer_live_input.h"
#include "peers/peer/peer_map.h"
#include "peers/peer/peer_outliers.h"

namespace cmap::peers {

struct PeerLoopOptions {
  // Sleep when a Step did no work; bounds the reaction time to a message.
  double idle_sleep_s = 0.002;
  // Before the first round, wait this long for every robot that shares a
  // separator with this one to come alive, so the team does not start with
  // one-robot rounds that are thrown away when the others appear.
  double startup_wait_s = 5.0;
  // Persist the estimate at most this often while a round runs (separator
  // changes and finished rounds are persisted at once).
  double persist_interval_s = 1.0;
  // Rewrite status.json at least this often.
  double status_interval_s = 0.5;
  // Recording runs: after the first round, landmark summaries are exchanged;
  // matching starts once none has arrived for team_matching_quiet_s (and
  // every live robot sent some, or team_matching_timeout_s passed).
  double team_matching_quiet_s = 3.0;
  double team_matching_timeout_s = 60.0;
  // Recording runs: 0 plays offline (the front end goes over the whole
  // recording before the peer joins); > 0 plays it back at this multiple of
  // real time (online mode): every online_epoch_s of recording the front end
  // goes on from the agent's latest estimate and the agent's graph grows.
  double playback_rate = 0.0;
  double online_epoch_s = 30.0;
};

// What the peer shows a ROS 2 system (peers/ros2/peer_publisher.h, docs/ROS2.md): its
// optimised path and the map -> <robot>/odom transform, on the domain and transports of
// `dds`. Off by default: tests and swarms that do not look at it pay nothing.
struct PeerRos2Options {
  bool enabled = false;
  double publish_period_s = 1.0;  // at most this often, while the estimate changes
  // The team map's clouds too (rt/<robot>/map_cloud, elevation_cloud), after each map
  // write, thinned to one point per map_voxel_m.
  bool map = true;
  double map_voxel_m = 0.5;
};

struct PeerConfig {
  RobotId robot_id = 0;
  std::string robot_name;           // for logs and outputs; default "robot<id>"
  DdsOptions dds;
  std::string g2o_folder;           // back-end-only source: <g2o_folder>/<robot_id>.g2o
  std::string dataset;              // or a recording; robot_name names the robot in it
  std::string front_end_config;     // FrontEndOptions YAML; empty: the defaults
  InformationPolicy information = InformationPolicy::kStrict;
  consensus::AgentOptions consensus;
  PeerLoopOptions loop;
  PeerMapOptions map;               // the team map (recording runs)
  PeerOutlierOptions outliers;      // PCM on separators and loop closures, stage 3's kernel
  PeerRos2Options ros2;
  PeerLiveOptions live;             // the robot's ROS 2 topics instead of its recording
  std::string output_dir;           // estimate, status, state and logs
  bool fresh = false;               // cmap-peer --fresh: ignore a state.json in output_dir
  // cmap-peer --false-team-matches: false team matches added to the own (false_team_matches.h).
  int false_team_matches = 0;
  mapping::FrontEndOptions front_end;  // loaded from front_end_config

  // Empty when valid; otherwise names the first bad field.
  bool IsValid(std::string* why) const;
};

// Reads `path`; NotFound / InvalidArgument naming the file (and key) on failure.
StatusOr<PeerConfig> LoadPeerConfig(const std::string& path);
// The effective configuration in the layout LoadPeerConfig reads.
std::string PeerConfigToYaml(const PeerConfig& config);

}  // namespace cmap::peers
