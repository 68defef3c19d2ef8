// RobotFrontEnd: one robot's path from its recorded data (docs/DATASET.md)
// to its share of the team pose graph, in the offline mode of the seed paper
// (ProcessRecording: match the whole run, then optimise) or its online mode
// (ProcessUntil, a piece at a time from the team's latest estimate):
//
//   1. vertices (keyframes): a scan becomes one after keyframe_period_s,
//      keyframe_distance_m of driving or keyframe_angle_deg of turning since
//      the last, whichever comes first, at the scan's own stamp and the
//      odometry (T_odom_body) interpolated there on SE(3); joined by
//      odometry constraints whose noise grows with the distance driven;
//  1b. optionally (scan_odometry), each increment also measured by
//      registering the vertex's scan to the scans of the last few metres,
//      and fused with the wheel increment (scan_odometry.h);
//   2. submaps: every submap_spacing_m of driving, the vertex scans of the
//      last submap_length_m are merged into that vertex's body frame (one
//      16-beam revolution holds too little structure on regolith to
//      describe), and the matcher's steps 1-3 turn it into a keyframe;
//   3. loop closures: each new keyframe is matched against the robot's own
//      keyframes at least loop_min_path_m of driving older, in a window
//      around its dead-reckoning pose, and kept when it agrees with that
//      within the drift it could have accumulated. Online too: the team
//      estimate moves while the robot drives, so a search placed by it would
//      find different closures from run to run; in dead reckoning a robot's
//      own graph is the same online and offline;
//   4. detections of other robots (detections.csv) become sightings
//      (sighting.h): composed with this robot's odometry to its vertex
//      nearest the stamp, for the target, whose ResolveSighting() composes
//      its own side into a separator between the two robots' vertices;
//   5. once the team estimate has put every robot in one frame, Summaries()
//      gives the landmark summaries to publish at that estimate, AddSummary()
//      takes the other robots', and MatchAgainstTeam() matches each own
//      keyframe against them: separators "from matching".
//
// Frames: a robot's vertices start in its own odometry frame; after the
// team's first consensus round, the poses passed to Summaries(),
// MatchAgainstTeam() and ProcessUntil() are in the team frame (the gauge
// robot's), and so are the vertices ProcessUntil() adds from then on. The
// front end never reads ground truth or T_world_odom.
//
// Not thread-safe; one owner (the peer's loop). Never aborts on data: a bad
// scan is counted and skipped, a bad summary is rejected with a Status.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/robot_subgraph.h"
#include "io/dataset.h"
#include "matching/options.h"
#include "matching/submap_matcher.h"
#include "mapping/scan_odometry.h"
#include "mapping/sighting.h"
#include "mapping/vertex_chooser.h"

namespace cmap::mapping {

struct FrontEndOptions {
  // A new vertex after this long, this much driving or this much turning
  // since the last, whichever comes first (time within a quarter of the
  // sensor's scan interval, so stamp jitter does not skip a scan).
  double keyframe_period_s = 1.0;
  double keyframe_distance_m = 2.0;
  double keyframe_angle_deg = 30.0;
  // A vertex whose stamp falls between odometry samples further apart than
  // this is an error naming the stamps: nothing says what happened in it.
  double odometry_max_gap_s = 0.5;
  // A detection is composed to a vertex at most this far from its stamp, on
  // each robot (so it also bounds the clock offset between robots it
  // tolerates); further, it is skipped and counted.
  double detection_max_offset_s = 0.6;
  // Odometry constraint noise between consecutive vertices: sigma =
  // max(min, per_m * distance driven). Wheel odometry drifts by about 2 %.
  double odometry_translation_sigma_per_m = 0.02;
  double odometry_min_translation_sigma_m = 0.005;
  double odometry_rotation_sigma_per_m = 0.002;  // rad per metre
  double odometry_min_rotation_sigma_rad = 0.002;
  // Each vertex's roll and pitch from the odometry sample at its stamp as an
  // attitude prior (pose_graph.h) with this sigma per tilt axis: a rover's
  // odometry is levelled by its IMU, so its tilt does not drift. 0: none,
  // for a recording whose odometry tilt is not referenced to gravity.
  double attitude_prior_sigma_rad = 0.0035;
  // Step 1b: consecutive vertices' scans registered and fused with the wheel
  // increment (scan_odometry.h); the scans use matching.preprocess and
  // matching.icp, and pass matching.constraint's gates.
  ScanOdometryOptions scan_odometry;
  // Submaps (keyframes for matching).
  double submap_spacing_m = 5.0;
  double submap_length_m = 10.0;
  // Loop closures against the robot's own keyframes.
  bool loop_closures = true;
  double loop_min_path_m = 30.0;
  // Accept a loop closure only within gate_m + gate_fraction * path of what
  // odometry says (translation), and gate_rad + gate_rad_per_m * path
  // (rotation): drift bounds, so a false match on look-alike terrain is refused.
  double loop_gate_m = 1.0;
  double loop_gate_fraction = 0.05;
  double loop_gate_rad = 0.1;
  double loop_gate_rad_per_m = 0.002;
  // Separators from this robot's detections of the others.
  bool detections = true;
  // Separators from matching against other robots' landmarks, accepted
  // within these bounds of the team estimate (which detections already
  // align to about a metre).
  bool team_matching = true;
  double team_gate_m = 3.0;
  double team_gate_rad = 0.2;
  matching::MatchingOptions matching;

  bool IsValid(std::string* why) const;
};

struct FrontEndStats {
  int vertices = 0;
  int keyframes = 0;
  int scans_rejected = 0;  // unreadable, or too little structure for features
  int scan_odometry_fused = 0;    // increments measured by registration too
  int scan_odometry_refused = 0;  // registration failed a gate: wheel alone
  int loop_closures = 0;
  int loop_closures_gated = 0;  // matched but refused by the odometry gate
  int scans_outside_odometry = 0;  // stamped before the first or after the last odometry sample
  int detection_separators = 0;    // sightings of this robot resolved into separators
  int sightings = 0;               // own detections composed and sent to their targets
  int detections_skipped = 0;      // own detections or others' sightings refused, by reason below
  std::map<std::string, int> detections_skipped_by_reason;
  int team_matches = 0;
  int team_matches_gated = 0;
  std::uint64_t summary_bytes = 0;  // keypoint and descriptor payload published
  // Why matches ended, by MatchTerminationName (loop closures and team matching).
  std::map<std::string, int> match_terminations;
  double scan_odometry_cpu_s = 0.0;  // thread CPU time in step 1b
  double features_cpu_s = 0.0;      // thread CPU time in steps 1-3
  double matching_cpu_s = 0.0;      // thread CPU time in steps 5-6
};

// Step 1's rule (vertex_chooser.h) for these options and this sensor: what
// a live intake must choose with to agree with the front end.
VertexRule VertexRuleFor(const FrontEndOptions& options, const SensorCalib& sensor);

class RobotFrontEnd {
 public:
  // `robot_name` must name a robot of `dataset`. Fails on invalid options,
  // an unknown robot, or a robot with no scans.
  static StatusOr<std::unique_ptr<RobotFrontEnd>> Create(const Dataset& dataset,
                                                         const std::string& robot_name,
                                                         const FrontEndOptions& options);

  // Steps 1-4 over the whole recording (offline mode). Scans that cannot be
  // read or described are counted in stats() and skipped; fails only when
  // the resulting graph cannot be built (e.g. a non-finite odometry pose).
  Status ProcessRecording();
  // Online mode: steps 1-4 for the vertices and detections stamped up to
  // until_s (robot clock) not processed yet. `estimate` is the team's latest
  // (T_team_body by key; empty before the first round): new vertices start
  // from the newest estimated vertex carried forward by dead reckoning.
  // Loop closures do not use it (step 3). Calls with a
  // growing until_s add to the subgraph; ProcessRecording() is one call with
  // until_s = infinity and no estimate. Fails as ProcessRecording().
  Status ProcessUntil(double until_s, const std::map<Key, Pose3>& estimate);
  // Step 1 alone: the vertices chosen (so VertexStamps() is complete), none
  // processed; ProcessUntil() does it first itself. Fails on an odometry gap.
  Status Plan();
  // Every vertex of the recording processed (live: and EndLive() called).
  bool done() const { return started_ && !live_open_ && processed_ == vertices_.size(); }

  // Live mode (cmap-peer --live): the robot's data arrives while it runs,
  // in stamp order. `dataset` gives the team, the robot's frames and its
  // calibration; its recorded odometry, scans and detections are ignored.
  // The Append calls grow the recording, ProcessUntil goes on over what it
  // has (vertices exist only where the odometry reaches), and done() waits
  // for EndLive(). Fails as Create, except that no scan is needed.
  static StatusOr<std::unique_ptr<RobotFrontEnd>> CreateLive(const Dataset& dataset,
                                                             const std::string& robot_name,
                                                             const FrontEndOptions& options);
  // An odometry sample (T_odom_body) later than the last. INVALID_ARGUMENT
  // for an earlier or equal stamp or a non-finite pose; nothing is changed.
  Status AppendOdometry(const StampedPose& sample);
  // Whether a scan stamped `stamp_s` would become the next vertex: later
  // than the last scan, within the odometry, and due by step 1's rule. A
  // scan it would not take need not be kept (or written).
  bool WantsScan(double stamp_s) const;
  // A scan file (docs/DATASET.md: PCD in the sensor frame) later than the
  // last and no later than the newest odometry sample (a scan the odometry
  // does not reach yet is held back by the caller). It becomes a vertex
  // when WantsScan says so; the file must stay readable while the front end
  // runs. Whether it became a vertex; INVALID_ARGUMENT otherwise.
  StatusOr<bool> AppendScan(const std::string& path, double stamp_s);
  // One of this robot's detections of another; INVALID_ARGUMENT when its
  // observer is another robot. Checked as a recorded one when processed.
  Status AppendDetection(const RobotDetection& detection);
  // T_body_sensor (e.g. from tf_static), before the first scan is read;
  // FAILED_PRECONDITION after.
  Status SetSensorExtrinsic(const Pose3& T_body_sensor);
  // No more data comes.
  void EndLive() { live_open_ = false; }
  bool live_open() const { return live_open_; }
  // The newest odometry stamp appended (-inf before any) and the stamp of
  // the newest processed vertex (-inf before any): how far behind the data
  // the graph is.
  double newest_odometry_stamp_s() const;
  double processed_until_s() const;
  // The stamp of the first vertex chosen but not processed yet, if any:
  // ProcessUntil(*NextVertexStamp()) processes exactly one.
  std::optional<double> NextVertexStamp() const;

  // The robot's subgraph: vertices at odometry, odometry constraints, loop
  // closures, and separators from the sightings of it it resolved.
  const RobotSubgraph& subgraph() const { return subgraph_; }
  // The stamp (the robot's clock) of every vertex chosen so far, by key.
  std::map<Key, double> VertexStamps() const;

  // Step 4, the observer's side: this robot's detections processed so far,
  // each composed to its nearest vertex, in stamp order; grows with
  // ProcessUntil. Send each to its target.
  const std::vector<Sighting>& sightings() const { return sightings_; }
  // Step 4, the target's side: another robot's sighting of this one, with
  // this robot's odometry from the stamp to its own nearest vertex composed
  // in, as a separator (observer keyframe -> own vertex), also added to the
  // subgraph. INVALID_ARGUMENT (counted, with its reason) for a sighting of
  // another robot, a non-finite pose or an indefinite covariance, a stamp
  // outside the recording or too far from any vertex; FAILED_PRECONDITION
  // (not counted: retry) while the vertices near the stamp are not processed.
  StatusOr<PoseConstraint> ResolveSighting(const Sighting& sighting);

  // Step 5. The summaries of every own keyframe at `estimate` (T_team_body
  // by vertex key; keyframes missing from it keep their last pose). Also
  // moves the robot's own landmarks there.
  std::vector<matching::LandmarkSummary> Summaries(const std::map<Key, Pose3>& estimate);
  // Another robot's summary; INVALID_ARGUMENT (nothing stored) when it fails
  // validation or claims to be this robot's.
  Status AddSummary(const matching::LandmarkSummary& summary);
  int num_keyframes() const { return static_cast<int>(keyframes_.size()); }
  // Landmarks in the store, own and received.
  int num_landmarks() const { return matcher_->landmarks().size(); }
  // Matches own keyframe `i` (0 <= i < num_keyframes()) against the other
  // robots' landmarks around its pose in `estimate`; a separator from the
  // matched keyframe's vertex to this one when accepted and within the gate.
  std::optional<PoseConstraint> MatchAgainstTeam(int i, const std::map<Key, Pose3>& estimate);

  const FrontEndStats& stats() const { return stats_; }
  RobotId robot() const { return robot_id_; }
  // The robot's name, frames and calibration (with a live extrinsic once
  // set), and its scans; its odometry is the chooser's, not kept here.
  const RobotDataset& description() const { return robot_; }

 private:
  struct Keyframe {
    int vertex = 0;  // index into vertices_
    matching::ScanFeatures features;
  };
  struct Vertex {
    std::uint64_t index = 0;  // key index: the vertex's place in stamp order
    int scan = 0;             // index into the recording
    double stamp_s = 0.0;
    double path_m = 0.0;  // distance driven since the start (wheel odometry)
    // Dead reckoning: wheel odometry, or with scan odometry the chain of
    // fused increments from the first wheel pose.
    Pose3 T_odom_body;
    Pose3 T_odom_body_wheel;  // the recorded odometry at stamp_s (its tilt is the IMU's)
  };
  struct Increment {  // from the previous vertex to this one
    Pose3 T_previous_current;
    Matrix6d information = Matrix6d::Zero();
  };

  RobotFrontEnd(const FrontEndOptions& options, RobotDataset robot, std::map<std::string, RobotId> ids,
                std::unique_ptr<matching::SubmapMatcher> matcher);
  static StatusOr<std::unique_ptr<RobotFrontEnd>> CreateFor(const Dataset& dataset, const std::string& robot_name,
                                                            const FrontEndOptions& options, bool live);
  Status SelectVertices();
  StatusOr<bool> ConsiderScan(std::size_t i);
  std::optional<int> NearestVertex(double stamp_s) const;
  Matrix6d RelativeCovariance(double path_a_m, double path_b_m) const;
  void SkipDetection(const std::string& reason);
  Increment WheelIncrement(std::size_t v) const;
  void ScanOdometryStep(std::size_t v);
  Status AddVertex(std::size_t v, const std::map<Key, Pose3>& estimate);
  Pose3 Predicted(int vertex, const std::map<Key, Pose3>& estimate) const;
  void MoveKeyframes(const std::map<Key, Pose3>& estimate);
  void KeyframesToDeadReckoning();
  bool RegisterIncrement(std::size_t v, const matching::PointCloud& scan);
  StatusOr<const matching::PointCloud*> CachedScan(int vertex);
  void AddDetections(double until_s);
  StatusOr<matching::PointCloud> BuildSubmap(int vertex);
  void AddSubmap(int vertex);
  void TryLoopClosure(int vertex, const matching::ScanFeatures& features);
  Key VertexKey(int vertex) const;

  FrontEndOptions options_;
  RobotDataset robot_;
  std::map<std::string, RobotId> robot_ids_;  // every robot of the dataset, by name
  RobotId robot_id_ = 0;
  std::unique_ptr<matching::SubmapMatcher> matcher_;
  VertexChooser chooser_;  // step 1, and the odometry (robot_.odometry is moved into it)
  std::vector<Vertex> vertices_;
  std::vector<Increment> increments_;  // increments_[v]: vertex v-1 -> v; [0] unused
  bool started_ = false;               // vertices selected, wheel increments computed
  bool keyframes_at_estimate_ = false;  // own keyframes in the store moved off dead reckoning
  bool live_open_ = false;             // live mode, and more data may come
  std::size_t processed_ = 0;          // vertices_[0, processed_) are in the subgraph
  double next_submap_m_ = 0.0;         // path at which the next submap is due
  std::vector<bool> detection_done_;   // by index into robot_.detections
  std::vector<Sighting> sightings_;
  std::map<std::uint64_t, int> vertex_by_index_;  // key index -> vertices_
  std::vector<Keyframe> keyframes_;
  // Vertex -> scan in body frame, the last max(submap_length_m,
  // scan_odometry.map_length_m) of driving: submaps and the scan-odometry map.
  std::map<int, matching::PointCloud> scan_cache_;
  RobotSubgraph subgraph_;
  FrontEndStats stats_;
};

}  // namespace cmap::mapping
