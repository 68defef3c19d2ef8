// What a running peer writes to its output directory, each file atomically
// so that a reader (cmap swarm, a test) never sees a torn file:
//   estimate.tum  own poses T_world_pose; stamp = the recording's stamp of the
//                 vertex (KeyIndex * keyframe period), or the index for a g2o team
//   estimate.g2o  own vertices at the estimate with the inner constraints
//   status.json   see PeerStatusReport (front-end counts under "front_end",
//                 the team map's under "map", bytes per topic under "topics")
//   map/          the team map's files (peer_map.h): cloud.ply, cloud.pcd,
//                 elevation.tif, elevation.png
//   state.json    the persisted state (peer_state.h)
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "consensus/agent.h"
#include "mapping/robot_front_end.h"
#include "peers/dds/dds_transport.h"
#include "peers/peer/peer_live_input.h"
#include "peers/peer/peer_map.h"
#include "peers/peer/peer_outliers.h"

namespace cmap::peers {

struct PeerPaths {
  std::string estimate_tum;
  std::string estimate_g2o;
  std::string vertex_stamps_csv;  // io/key_stamps.h
  std::string status_json;
  std::string state_json;
};
PeerPaths MakePeerPaths(const std::string& output_dir);

// The contents of status.json: the agent's summary, what the transport saw,
// and when things happened (seconds since the peer started, steady clock).
struct PeerStatusReport {
  RobotId robot = 0;
  std::string name;
  long pid = 0;
  std::uint32_t incarnation = 0;
  bool recovered = false;        // started from a persisted state
  double elapsed_s = 0.0;
  double round_started_s = 0.0;  // when the current round began
  double done_s = -1.0;          // when the current round finished; -1 while running
  std::vector<RobotId> live_robots;
  int poses = 0;
  int separators = 0;
  int received_separators = 0;
  consensus::AgentSummary summary;
  std::map<Key, Pose3> held_poses;  // of lost neighbours (Agent::HeldPoses)
  std::map<std::string, TopicStats> topics;
  std::uint64_t samples_rejected = 0;
  std::map<std::string, std::uint64_t> rejections_by_reason;  // "<topic>/<reason>"
  std::map<std::string, std::uint64_t> caps_hit;  // "<topic>/robot<n>": dropped over a neighbour cap
  std::optional<PeerMapStats> map;  // with a team map
  std::optional<PeerLiveStats> live;  // cmap-peer --live
  // Recording runs: team matching is still to come or under way, so a
  // finished round is not the end (status.json's "done" stays false).
  bool busy = false;
  std::string front_end_phase;  // empty without a front end
  std::optional<mapping::FrontEndStats> front_end;
  double keyframe_period_s = 0.0;  // the front end's longest time between vertices
  // The outlier test (peer_outliers.h): per robot pair, and the loop closures.
  bool pcm_enabled = false;
  std::vector<outliers::PairState> pcm_pairs;
  LoopClosureReport loop_closures;
  int pcm_waiting = 0;
  int chains_refused = 0;
  int false_team_matches_injected = 0;  // cmap-peer --false-team-matches (false_team_matches.h)
};

Status WriteStatusJson(const std::string& path, const PeerStatusReport& report);

// The front end's counters as status.json's "front_end" holds them (and
// `cmap map` prints them).
nlohmann::json FrontEndStatsJson(const mapping::FrontEndStats& stats);
// estimate.tum, estimate.g2o and vertex_stamps.csv of `problem` at
// `estimate`. A vertex's TUM stamp is its stamp in `stamps` (the recording's,
// so `cmap eval --gt groundtruth.tum --est estimate.tum` associates
// directly), or its KeyIndex when it has none (a team from g2o files has no
// stamps; no vertex_stamps.csv is written then).
Status WriteEstimate(const PeerPaths& paths, const RobotSubgraph& problem,
                     const std::map<Key, Pose3>& estimate, const std::map<Key, double>& stamps);

}  // namespace cmap::peers
