// Peer: one robot's cmap-peer, a consensus Agent over DdsTransport.
//
// Start-up: the persisted state in <output>/state.json when it exists (a
// restart: incarnation + 1), else the robot's file of the multi-robot g2o
// folder (ReadMultiRobotFolder's split of <g2o_folder>/<id>.g2o into inner
// graph and separators), else the robot's recording in a dataset, run
// through the front end (mapping/robot_front_end.h: odometry, loop
// closures, separators from its detections). The new incarnation is persisted before the peer
// joins the domain, so even a peer killed during start-up comes back newer.
// It publishes its separators (durable, for peers that start later), waits
// up to loop.startup_wait_s for its neighbours, then runs the Agent.
//
// Outliers (peer_outliers.h): loop closures are tested against the robot's
// own odometry before the agent is made; every separator (from the data,
// the topic, detections, team matching) is a candidate of the robot pair's
// consistency test, which runs on both robots' odometry chains (published
// on cmap/odometry_chains at start and whenever the graph grows), and the
// agent holds exactly the separators it keeps: a later run may withdraw
// one (Agent::RemoveSeparator) or readmit it.
//
// Run loop (one thread): take new separators from the topic (each one that
// touches this robot and is new becomes a candidate; what the test keeps
// is added to the agent, which starts a round), start a new round once the current one is finished if a robot
// that had left the live set came back during it (a paused peer resumed
// with its old incarnation; a restarted peer's new incarnation and a late
// starter already make the agents start one), Step the agent with a steady clock,
// persist and write outputs (peer_outputs.h) on change, sleep briefly when
// idle. With a recording, team matching follows the first finished round:
// publish the keyframes' landmark summaries at the team estimate, collect the
// others' until they stop arriving, match each own keyframe against them
// (one per loop pass, so the agent keeps answering), then publish the new
// separators, which starts the next round everywhere. Until then the status
// says busy, so nobody mistakes the first round for the end.
// Online mode (loop.playback_rate > 0; peer_playback.cpp): the front end starts with the first
// instant of the recording only; every loop.online_epoch_s of recording
// (played at playback_rate times real time) it goes on from the agent's
// estimate, the agent's graph grows (Agent::Extend) and new detections are
// published; separators from others to vertices not played yet wait. Team
// matching follows the end of the recording, as offline; busy until then.
// Live mode (live.enabled, peer_live_input.h) is online mode on the robot's
// ROS 2 topics: the peer waits for its first vertex before it starts, takes
// what arrived on every loop pass, processes one vertex per pass and grows
// the agent's graph every online_epoch_s of data; the data has ended when
// nothing arrives for live.end_after_s; the team map and the ROS 2 outputs get the
// same scans and odometry (LiveHandover). A live peer restarted from its state
// does not take live data again (its topics cannot be replayed to it).
// With ros2.enabled the loop also publishes the estimate as ROS 2 topics
// (peer_ros2_output.h). A robot that leaves needs no new round: the agent finishes the
// current one without it and keeps its last estimates.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "common/status.h"
#include "consensus/agent.h"
#include "mapping/robot_front_end.h"
#include "peers/dds/dds_transport.h"
#include "peers/peer/false_team_matches.h"
#include "peers/peer/peer_config.h"
#include "peers/peer/peer_live_input.h"
#include "peers/peer/peer_map.h"
#include "peers/peer/peer_outliers.h"
#include "peers/peer/peer_outputs.h"
#include "peers/peer/peer_ros2_output.h"
#include "peers/peer/peer_state.h"

namespace cmap::peers {

class Peer {
 public:
  // Fails for an unreadable data folder or state file, a robot the folder
  // does not hold, an output directory that cannot be created, or a DDS
  // domain that cannot be joined.
  // With a recording, the front end runs here, before the peer joins the
  // domain (tens of seconds for a few hundred metres of driving); `stop`
  // (may be null; set from a signal handler) is read between its vertices,
  // and once it is set Create returns CANCELLED within one vertex's work.
  static StatusOr<std::unique_ptr<Peer>> Create(const PeerConfig& config,
                                                const std::atomic<bool>* stop = nullptr);
  ~Peer();

  // Runs until `stop` becomes true (set from a signal handler). Returns OK
  // on a clean stop, or the first error writing state or outputs.
  Status Run(const std::atomic<bool>& stop);

 private:
  Peer(PeerConfig config, PeerState state, bool recovered);
  Status Start(const std::atomic<bool>& stop);
  void TakeSeparators();
  void RefuseSeparator(const SeparatorSample& s, const std::string& reason, const std::string& why);
  void TakeChains();
  void PublishChain();
  void Offer(const PoseConstraint& separator, SeparatorOrigin origin);
  void ApplyOutlierDecision();
  void PublishSightings();
  std::map<Key, double> OwnStamps(const std::map<Key, Pose3>& poses) const;
  void TakeSightings();
  Status CreateLiveInput();
  Status WaitForLiveData(const std::atomic<bool>& stop);
  void FeedLiveInput();
  bool FrontEndAhead() const;
  bool Playing() const;
  void StepPlayback();
  void StepLive();
  bool ProcessFrontEnd(double until_s);
  void ExtendAgent(const std::string& what);
  void TakeSummaries();
  void StepTeamMatching();
  void AddFalseTeamMatches();
  void StepMap();
  void PublishTrajectory();
  void PublishMapToRos2();
  void WatchMembership();
  Status RejoinAfterStop();
  Status Persist();
  Status WriteOutputs(bool estimate);
  double Now() const;

  PeerConfig config_;
  PeerPaths paths_;
  PeerState state_;
  bool recovered_ = false;
  std::unique_ptr<DdsTransport> transport_;
  std::unique_ptr<consensus::Agent> agent_;
  // Every separator passes through it; the agent holds what it keeps.
  std::optional<PeerOutliers> outliers_;
  // Recording runs only (null for a g2o folder or a recovered state).
  std::unique_ptr<mapping::RobotFrontEnd> front_end_;
  std::map<Key, double> vertex_stamps_;  // the recording's stamp of each own vertex; empty for a g2o team
  enum class TeamMatching { kOff, kWaitingForRound, kCollecting, kMatching, kDone };
  TeamMatching team_matching_ = TeamMatching::kOff;
  double summaries_published_s_ = 0.0;
  double last_summary_s_ = 0.0;
  std::set<RobotId> summary_senders_;
  std::map<Key, Pose3> matching_estimate_;  // the estimate the summaries went out at; matching runs against it
  int next_keyframe_ = 0;
  std::vector<PoseConstraint> matched_;
  // Keyframe poses of the summaries sent and taken, for false team matches on request.
  std::vector<KeyframePose> own_keyframes_, others_keyframes_;
  int false_team_matches_injected_ = 0;
  std::unique_ptr<PeerMap> map_;  // null without a recording or with map.enabled false
  std::unique_ptr<PeerRos2Output> ros2_;  // null unless ros2.enabled
  std::unique_ptr<PeerLiveInput> live_input_;   // null unless live.enabled (and not restarted from a state)
  std::uint32_t trajectory_publication_ = 0;
  // Online mode (loop.playback_rate > 0).
  double playback_start_s_ = 0.0;  // Now() when the agent started: recording time 0
  double next_epoch_s_ = 0.0;      // recording time the front end plays to next
  std::vector<SeparatorSample> pending_separators_;  // to own vertices not played yet
  // The front end's constraints and attitude priors already in the agent
  // (online and live: Agent::Extend gets those after them).
  // The agent's estimate at the end of the last finished round: what the
  // front end plays on from (empty before the first: dead reckoning).
  std::map<Key, Pose3> settled_estimate_;
  std::size_t handed_constraints_ = 0;
  std::size_t handed_priors_ = 0;
  // Well-formed separators this peer could not take, by reason, as
  // status.json's rejections_by_reason ("cmap/separators/<reason>") has them.
  std::map<std::string, std::uint64_t> separators_refused_;
  std::vector<mapping::Sighting> pending_sightings_;  // of own vertices not played yet
  std::size_t published_sightings_ = 0;               // front_end_->sightings() sent so far
  double start_time_ = 0.0;  // steady clock at construction, seconds
  double last_persist_s_ = -1e9;
  double last_status_s_ = -1e9;
  double last_loop_s_ = -1.0;      // wall and process CPU time of the previous
  double last_loop_cpu_s_ = -1.0;  // loop iteration, to notice being stopped
  double round_started_s_ = 0.0;
  double done_s_ = -1.0;
  std::uint32_t round_ = 0;
  bool dirty_ = false;  // the estimate changed since the last persist
  std::vector<RobotId> live_;     // LiveRobots() at the last check
  std::set<RobotId> departed_;    // left the live set and not back yet
  bool join_pending_ = false;     // a departed robot came back during round join_round_
  std::uint32_t join_round_ = 0;
};

}  // namespace cmap::peers
