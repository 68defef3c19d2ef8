// RunSwarm: one cmap-peer process per robot on this host, over DDS on one
// domain, on loopback only or each peer in a network namespace of its own
// (SwarmOptions::netns), with a fault schedule; waits until the team has
// converged or a timeout, stops every process it started (by pid: SIGTERM,
// then SIGKILL), and evaluates the result against the centralised optimum.
//
// The team has finished when every fault has fired and, for settle_s
// without interruption, every peer whose process runs (and is not paused)
// reports in its status.json (written by that very process) a finished
// round, the same round number as the others, and exactly the running
// peers as live. It has converged if each of those rounds ended CONVERGED
// or PEER_LOST (not NO_CONVERGENCE or FAILURE).
#pragma once

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "peers/dds/dds_transport.h"
#include "peers/swarm/scenario.h"

namespace cmap::peers {

struct SwarmOptions {
  std::string peer_binary;      // path of cmap-peer
  std::string data_override;    // --data: replaces the scenario's data
  std::string out_dir;          // every peer's outputs and logs: <out_dir>/<peer>/
  int domain_id = -1;           // -1: the scenario's, else derived from the pid
  double timeout_s = 0.0;       // <= 0: the scenario's
  std::vector<Fault> faults;    // added to the scenario's
  bool compare_in_process = false;  // also run the same team on consensus::RunTeam
  double playback_rate = -1.0;      // >= 0: every peer's --rate (online mode when > 0)
  double online_epoch_s = -1.0;     // > 0: every peer's --epoch
  // Each peer in a network namespace of its own (NetworkLab, tagged with the
  // domain id), speaking only through its interface; needs root. Network
  // faults (loss, partition) need it.
  bool netns = false;
  bool no_multicast = false;  // with netns: multicast dropped, discovery by initial peers
  // DDS Security: a keystore for the team's robots (src/security/keystore.h)
  // in <out_dir>/keystore, made unless one is there already, and every
  // peer run with it (--keystore).
  bool secure = false;
  // Live (issue 17): every peer runs with --live, fed by a `cmap replay` of
  // its robot (replay_binary, "<cmap> replay") at live_rate times real time
  // on the same domain, started once the peer is up; a restarted peer is
  // not fed again (a live peer cannot replay its topics from a state).
  bool live = false;
  std::string replay_binary;   // the cmap binary
  double live_rate = 1.0;
  bool ros2_outputs = false;   // every peer with --ros2 (rviz2-ready topics)
  bool verbose = true;              // progress on stderr; false: warnings only
  // When set and it becomes true (a signal), the run stops early: every peer
  // is still stopped and the result says it was interrupted. Not owned.
  const std::atomic<bool>* interrupted = nullptr;
};

struct RobotReport {
  std::string name;
  RobotId robot = 0;
  int poses = 0;
  int separators = 0;
  std::uint64_t bytes_sent = 0;  // DDS serialised bytes, all topics
  std::map<std::string, TopicStats> topics;
  // The team map's share of bytes_sent: its chunks (cmap/map_chunks) and its
  // trajectories (cmap/map_trajectories).
  std::uint64_t chunk_bytes_sent = 0;
  std::uint64_t trajectory_bytes_sent = 0;
  std::optional<double> ate_m;   // RMSE against ground truth after one team-wide SE(3) alignment
  // Recordings only (the front end's and the dataset's figures):
  std::optional<double> ate_odometry_m;  // dead reckoning from the true start pose
  // The same dead reckoning SE(3)-aligned on its own (evaluation/team_accuracy.h says why).
  std::optional<double> ate_odometry_aligned_m;
  std::optional<double> ate_ratio;          // ate_m / ate_odometry_m
  std::optional<double> ate_ratio_aligned;  // ate_m / ate_odometry_aligned_m
  std::optional<double> distance_m;      // ground-truth path from its first evaluated pose to the last
  std::optional<double> drift_odometry_percent;  // dead reckoning's final error / distance
  int separators_found = 0;              // detections and team matches this robot made
  int loop_closures = 0;
  // Detections (mapping/sighting.h): this robot's own sent to their targets,
  // others' of it completed into separators, and both kinds refused, by reason.
  bool from_recording = false;           // the peer ran a front end (status.json has its counters)
  int sightings = 0;
  int detections_used = 0;
  int detections_skipped = 0;
  std::map<std::string, int> detections_skipped_by_reason;
  double keyframe_period_s = 1.0;        // the front end's longest time between vertices
  // Live runs (status.json's "live"): scans that became vertices, scans
  // between keyframes, scans dropped under back-pressure, messages refused.
  bool live = false;
  std::int64_t scans_used = 0;
  std::int64_t scans_between_keyframes = 0;
  std::int64_t scans_dropped = 0;
  std::int64_t live_rejected = 0;
  std::string termination;
  std::uint32_t incarnation = 0;
  std::uint32_t round = 0;
  std::uint64_t samples_rejected = 0;
  double local_cost = 0.0;
  double round_seconds = 0.0;    // duration of its last finished round; 0 if unfinished
  double chi2_share = 0.0;       // local_cost over the sum of all robots' local costs
  int exit_status = 0;           // of the last process: 0 after a clean SIGTERM, -9 if killed
};

struct InProcessComparison {
  double chi2 = 0.0;
  double wall_s = 0.0;
  double relative_difference = 0.0;  // |final_chi2 - chi2| / chi2
};

struct SwarmResult {
  std::string scenario;
  bool converged = false;
  double seconds = 0.0;  // launch of the first peer to the start of the settled state
  // The longest final round of any peer (its start to its end, as the peer
  // timed it): the solve over DDS without process start-up and discovery.
  double round_seconds = 0.0;
  std::uint32_t rounds = 0;
  double final_chi2 = 0.0;        // merged graph at the peers' estimates
  double centralised_chi2 = 0.0;  // SolvePoseGraph on the merged graph
  double relative_gap = 0.0;      // (final - centralised) / centralised
  std::vector<RobotReport> robots;
  std::optional<InProcessComparison> in_process;
  std::string message;  // why it did not converge, if it did not
};

// Fails when the scenario's data or peer configs cannot be read, a peer
// cannot be started, or a peer left no estimate to evaluate. A team that
// does not converge in time is a result with converged == false.
StatusOr<SwarmResult> RunSwarm(const SwarmScenario& scenario, const SwarmOptions& options);

std::string SwarmResultToJson(const SwarmResult& result);
std::string SwarmResultToTable(const SwarmResult& result);

}  // namespace cmap::peers
