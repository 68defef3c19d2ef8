// SubmapMatcher: one robot's submap-matching front end (the seed paper's
// Submap Matching component), from a scan to a pose-graph constraint.
//
//   ExtractFeatures  steps 1-3: filter + voxel + normals, keypoints, descriptors
//   AddKeyframe      step 4: own keyframe -> landmark store (+ its dense surface
//                    for ICP); returns the LandmarkSummary to publish
//   AddSummary       step 4: another robot's summary -> the same store
//   Match            steps 5-6: window query, mutual descriptor matches,
//                    RANSAC + SVD, ICP, gates and information matrix
//
// Transport-agnostic: the peer feeds scans and summaries in and publishes what
// comes out; nothing here knows DDS or threads. Frames: scans and features in
// the scan (sensor) frame, landmarks and poses in ENU (T_enu_x maps x into ENU).
//
// Not thread-safe (it owns the store and a random generator); one matcher per
// robot, driven from one thread. Never aborts on data: every failure is a
// Status or a MatchConstraint termination.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>

#include "common/status.h"
#include "geometry/pose3.h"
#include "matching/constraint.h"
#include "matching/icp.h"
#include "matching/landmark_store.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

// Time per stage of one scan, milliseconds of the calling thread's CPU time
// (CLOCK_THREAD_CPUTIME_ID): the cost on one core, whatever else runs.
struct StageTimings {
  double filter_ms = 0.0;
  double normals_ms = 0.0;
  double keypoints_ms = 0.0;
  double descriptors_ms = 0.0;
  double matching_ms = 0.0;  // window query + descriptor matching + mutual check
  double svd_ms = 0.0;       // RANSAC over triplets + SVD refit
  double icp_ms = 0.0;
  double total_ms() const {
    return filter_ms + normals_ms + keypoints_ms + descriptors_ms + matching_ms + svd_ms + icp_ms;
  }
};

// Which stored keyframes a match may use (e.g. to skip the robot's own last
// few keyframes, which trivially overlap the current scan). Empty: all.
using KeyframeFilter = std::function<bool(const KeyframeId&)>;

class SubmapMatcher {
 public:
  // INVALID_ARGUMENT naming the field when `options` is invalid.
  static StatusOr<std::unique_ptr<SubmapMatcher>> Create(const MatchingOptions& options,
                                                         std::uint32_t robot_id);

  // Steps 1-3 on a scan in its sensor frame. FPFH for XYZ clouds, colour SHOT
  // when the scan has colours. Fails (a Status, never an abort) on an empty
  // or inconsistent cloud, too few points, or too few keypoints. `timings`
  // may be null; its filter..descriptors fields are written.
  StatusOr<ScanFeatures> ExtractFeatures(const PointCloud& scan_in_sensor,
                                         StageTimings* timings = nullptr) const;

  // Stores an own keyframe: its landmarks (deduplicated) and its surface as an
  // ICP target. Returns the summary to publish to the other robots.
  StatusOr<LandmarkSummary> AddKeyframe(std::uint64_t keyframe_id, double stamp_s,
                                        const Pose3& T_enu_keyframe,
                                        const ScanFeatures& keyframe_features);

  // Stores another robot's summary. INVALID_ARGUMENT (store unchanged) when it
  // fails ValidateSummary.
  StatusOr<InsertStats> AddSummary(const LandmarkSummary& summary);

  // Online mode: moves a keyframe's landmarks after the optimiser moved it.
  Status UpdateKeyframePose(const KeyframeId& keyframe, const Pose3& T_enu_keyframe);

  // Steps 5-6: matches the scan against the landmarks within window_radius_m
  // of T_enu_scan_guess's position. The guess only places the window; the
  // transform comes from the data. `timings` may be null; its matching, svd
  // and icp fields are written. A function of its arguments and the store
  // alone: RANSAC is seeded from random_seed and the match's own sizes on
  // every call, so a match does not depend on how many came before it (live,
  // the calls before a loop closure differ from run to run; one more would
  // otherwise change every later sample drawn).
  MatchConstraint Match(const ScanFeatures& scan, const Pose3& T_enu_scan_guess,
                        StageTimings* timings = nullptr, const KeyframeFilter& filter = {}) const;

  const LandmarkStore& landmarks() const { return store_; }
  const MatchingOptions& options() const { return options_; }
  std::uint32_t robot_id() const { return robot_id_; }

 private:
  SubmapMatcher(const MatchingOptions& options, std::uint32_t robot_id);

  struct WindowPairs;
  WindowPairs FindPairs(const ScanFeatures& scan, const Pose3& T_enu_scan_guess,
                        const KeyframeFilter& filter) const;
  KeyframeId DominantKeyframe(const WindowPairs& pairs, const std::vector<int>& inliers) const;
  void Refine(const ScanFeatures& scan, const WindowPairs& pairs,
              const std::vector<int>& ransac_inliers, const Pose3& T_enu_scan_ransac,
              MatchConstraint* constraint) const;

  MatchingOptions options_;
  std::uint32_t robot_id_;
  LandmarkStore store_;
  std::map<KeyframeId, std::shared_ptr<const IcpTarget>> icp_targets_;
};

}  // namespace cmap::matching
