#include "matching/submap_matcher.h"

#include <time.h>

#include <random>
#include <utility>

#include "common/clock.h"
#include "graph/information.h"
#include "matching/correspondences.h"
#include "matching/descriptors.h"
#include "matching/keypoints.h"
#include "matching/preprocess.h"
#include "matching/rigid_estimation.h"

namespace cmap::matching {
namespace {

// CPU time of the calling thread: what a stage costs on one core, unaffected
// by other processes sharing the machine.
class Stopwatch {
 public:
  // Milliseconds since the previous lap (or construction).
  double Lap() {
    const double now = NowMs();
    const double ms = now - last_;
    last_ = now;
    return ms;
  }

 private:
  static double NowMs() { return 1e3 * ThreadCpuSeconds(); }
  double last_ = NowMs();
};

Status CheckFeatures(const ScanFeatures& scan) {
  const FeatureSet& f = scan.features;
  if (f.dimension() == 0) return InvalidArgument("unknown descriptor kind");
  if (f.keypoints.empty()) return InvalidArgument("the scan has no keypoints");
  if (f.descriptors.size() != f.size() * static_cast<std::size_t>(f.dimension())) {
    return InvalidArgument("descriptor rows do not match the keypoints");
  }
  if (scan.surface.normals.size() != scan.surface.points.size()) {
    return InvalidArgument("surface normals do not match its points");
  }
  return Status::Ok();
}

MatchConstraint Rejected(MatchTermination termination, std::string message,
                         MatchConstraint constraint) {
  constraint.termination = termination;
  constraint.message = std::move(message);
  constraint.information.setZero();
  return constraint;
}

}  // namespace

// The descriptor pairs of one scan against the landmarks in its window.
struct SubmapMatcher::WindowPairs {
  std::vector<int> window;                   // landmark indices
  std::vector<Correspondence> pairs;         // source: keypoint row; target: position in `window`
  std::vector<Eigen::Vector3d> scan_points;  // per pair, scan frame
  std::vector<Eigen::Vector3d> landmark_points;  // per pair, ENU
};

SubmapMatcher::SubmapMatcher(const MatchingOptions& options, std::uint32_t robot_id)
    : options_(options),
      robot_id_(robot_id),
      store_(options.landmarks) {}

StatusOr<std::unique_ptr<SubmapMatcher>> SubmapMatcher::Create(const MatchingOptions& options,
                                                               std::uint32_t robot_id) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument("matching options: " + why);
  return std::unique_ptr<SubmapMatcher>(new SubmapMatcher(options, robot_id));
}

StatusOr<ScanFeatures> SubmapMatcher::ExtractFeatures(const PointCloud& scan_in_sensor,
                                                      StageTimings* timings) const {
  StageTimings local;
  StageTimings& t = timings != nullptr ? *timings : local;
  Stopwatch watch;
  // Step 1: filter NaN and range, voxel-downsample, then normals.
  StatusOr<PointCloud> filtered = FilterAndDownsample(scan_in_sensor, options_.preprocess);
  t.filter_ms = watch.Lap();
  if (!filtered.ok()) return filtered.status();
  StatusOr<SurfaceCloud> surface = EstimateNormals(*filtered, options_.preprocess);
  t.normals_ms = watch.Lap();
  if (!surface.ok()) return surface.status();
  // Step 2: keypoints (Harris 3D by default).
  const StatusOr<std::vector<int>> keypoints = DetectKeypoints(*surface, options_.keypoints);
  t.keypoints_ms = watch.Lap();
  if (!keypoints.ok()) return keypoints.status();
  // Step 3: FPFH or colour SHOT at the keypoints.
  StatusOr<FeatureSet> features = ComputeDescriptors(*surface, *keypoints, options_.descriptors);
  t.descriptors_ms = watch.Lap();
  if (!features.ok()) return features.status();
  if (features->size() < static_cast<std::size_t>(options_.keypoints.min_keypoints)) {
    return FailedPrecondition(std::to_string(features->size()) +
                              " keypoints with a valid descriptor, fewer than min_keypoints");
  }
  return ScanFeatures{std::move(*surface), std::move(*features)};
}

StatusOr<LandmarkSummary> SubmapMatcher::AddKeyframe(std::uint64_t keyframe_id, double stamp_s,
                                                     const Pose3& T_enu_keyframe,
                                                     const ScanFeatures& keyframe_features) {
  CMAP_RETURN_IF_ERROR(CheckFeatures(keyframe_features));
  LandmarkSummary summary = MakeLandmarkSummary(robot_id_, keyframe_id, stamp_s, T_enu_keyframe,
                                                keyframe_features.features);
  const StatusOr<InsertStats> inserted = store_.Insert(summary);
  if (!inserted.ok()) return inserted.status();
  icp_targets_[KeyframeId{robot_id_, keyframe_id}] =
      std::make_shared<const IcpTarget>(keyframe_features.surface);
  return summary;
}

StatusOr<InsertStats> SubmapMatcher::AddSummary(const LandmarkSummary& summary) {
  return store_.Insert(summary);
}

Status SubmapMatcher::UpdateKeyframePose(const KeyframeId& keyframe, const Pose3& T_enu_keyframe) {
  return store_.UpdateKeyframePose(keyframe, T_enu_keyframe);
}

SubmapMatcher::WindowPairs SubmapMatcher::FindPairs(const ScanFeatures& scan,
                                                    const Pose3& T_enu_scan_guess,
                                                    const KeyframeFilter& filter) const {
  WindowPairs result;
  const FeatureSet& features = scan.features;
  for (int i : store_.QueryWindow(T_enu_scan_guess.translation,
                                  options_.correspondences.window_radius_m, features.kind)) {
    if (!filter || filter(store_.landmark(i).keyframe)) result.window.push_back(i);
  }
  const int dim = features.dimension();
  std::vector<float> landmark_rows;
  landmark_rows.reserve(result.window.size() * static_cast<std::size_t>(dim));
  for (int i : result.window) {
    const std::vector<float>& d = store_.landmark(i).descriptor;
    landmark_rows.insert(landmark_rows.end(), d.begin(), d.end());
  }
  const DescriptorRows scan_rows{features.descriptors.data(), static_cast<int>(features.size()), dim};
  const DescriptorRows window_rows{landmark_rows.data(), static_cast<int>(result.window.size()), dim};
  if (options_.correspondences.prior_radius_m > 0.0) {
    std::vector<Eigen::Vector3d> scan_in_enu, window_in_enu;
    for (const Eigen::Vector3f& p : features.keypoints) scan_in_enu.push_back(T_enu_scan_guess * p.cast<double>());
    for (int i : result.window) window_in_enu.push_back(store_.landmark(i).position_in_enu);
    result.pairs = MatchDescriptorsNearPrior(scan_rows, scan_in_enu, window_rows, window_in_enu,
                                             options_.correspondences.prior_radius_m, options_.correspondences);
  } else {
    result.pairs = MatchDescriptors(scan_rows, window_rows, options_.correspondences);
  }
  for (const Correspondence& c : result.pairs) {
    result.scan_points.push_back(
        features.keypoints[static_cast<std::size_t>(c.source)].cast<double>());
    result.landmark_points.push_back(
        store_.landmark(result.window[static_cast<std::size_t>(c.target)]).position_in_enu);
  }
  return result;
}

KeyframeId SubmapMatcher::DominantKeyframe(const WindowPairs& pairs,
                                           const std::vector<int>& inliers) const {
  std::map<KeyframeId, int> votes;
  for (int i : inliers) {
    const int landmark =
        pairs.window[static_cast<std::size_t>(pairs.pairs[static_cast<std::size_t>(i)].target)];
    ++votes[store_.landmark(landmark).keyframe];
  }
  KeyframeId best;
  int best_votes = -1;
  for (const auto& [keyframe, count] : votes) {
    if (count > best_votes) {
      best = keyframe;
      best_votes = count;
    }
  }
  return best;
}

void SubmapMatcher::Refine(const ScanFeatures& scan, const WindowPairs& pairs,
                           const std::vector<int>& ransac_inliers, const Pose3& T_enu_scan_ransac,
                           MatchConstraint* constraint) const {
  constraint->matched_keyframe = DominantKeyframe(pairs, ransac_inliers);
  const Pose3 T_enu_keyframe = *store_.KeyframePose(constraint->matched_keyframe);
  const Pose3 T_keyframe_scan_guess = T_enu_keyframe.Inverse() * T_enu_scan_ransac;
  const auto target = icp_targets_.find(constraint->matched_keyframe);
  // Kept on failure too: the RANSAC estimate helps diagnose a rejected match.
  constraint->T_keyframe_scan = T_keyframe_scan_guess;
  constraint->T_keyframe_scan_ransac = T_keyframe_scan_guess;
  constraint->T_enu_scan = T_enu_scan_ransac;

  Matrix6d hessian;
  int inliers = 0;
  if (target != icp_targets_.end()) {
    constraint->refinement = Refinement::kIcpPointToPlane;
    const IcpResult icp =
        AlignPointToPlane(ThinToVoxels(scan.surface.points, options_.icp.source_voxel_size_m),
                          *target->second, T_keyframe_scan_guess, options_.icp);
    constraint->icp_iterations = icp.iterations;
    if (icp.termination != IcpTermination::kConverged) {
      *constraint =
          Rejected(MatchTermination::kIcpFailed,
                   std::string("icp: ") + IcpTerminationName(icp.termination), *constraint);
      return;
    }
    constraint->T_keyframe_scan = icp.T_target_source;
    constraint->score_rmse_m = icp.fitness_rmse_m;
    constraint->overlap = icp.overlap;
    constraint->num_icp_inliers = inliers = icp.num_inliers;
    hessian = icp.hessian;
  } else {
    constraint->refinement = Refinement::kKeypointsOnly;
    constraint->overlap = static_cast<double>(ransac_inliers.size()) / pairs.pairs.size();
    inliers = static_cast<int>(ransac_inliers.size());
    hessian = PointToPointHessian(T_keyframe_scan_guess, pairs.scan_points, ransac_inliers);
  }
  constraint->T_enu_scan = T_enu_keyframe * constraint->T_keyframe_scan;
  std::string why;
  constraint->termination =
      ApplyGates(constraint->refinement, inliers, constraint->overlap, constraint->score_rmse_m,
                 hessian, options_.constraint, &why);
  constraint->message = why;
  if (!constraint->accepted()) return;
  constraint->information =
      InformationFromHessian(hessian, constraint->score_rmse_m, options_.constraint);
  const Status check = CheckInformation(constraint->information);
  if (!check.ok())
    *constraint = Rejected(MatchTermination::kDegenerate, check.message(), *constraint);
}

MatchConstraint SubmapMatcher::Match(const ScanFeatures& scan, const Pose3& T_enu_scan_guess,
                                     StageTimings* timings, const KeyframeFilter& filter) const {
  StageTimings local;
  StageTimings& t = timings != nullptr ? *timings : local;
  MatchConstraint constraint;
  constraint.T_enu_scan = T_enu_scan_guess;
  const Status valid = CheckFeatures(scan);
  if (!valid.ok()) return Rejected(MatchTermination::kInvalidInput, valid.message(), constraint);
  if (!T_enu_scan_guess.IsValid(1e-3)) {
    return Rejected(MatchTermination::kInvalidInput, "invalid pose guess", constraint);
  }
  Stopwatch watch;
  // Step 5a: mutual best descriptor pairs against the landmarks in the window.
  const WindowPairs pairs = FindPairs(scan, T_enu_scan_guess, filter);
  t.matching_ms = watch.Lap();
  constraint.num_window_landmarks = static_cast<int>(pairs.window.size());
  constraint.num_correspondences = static_cast<int>(pairs.pairs.size());
  const int min_pairs = options_.correspondences.min_correspondences;
  if (constraint.num_window_landmarks < min_pairs) {
    return Rejected(MatchTermination::kNoLandmarksInWindow,
                    std::to_string(pairs.window.size()) + " landmarks in the window", constraint);
  }
  if (constraint.num_correspondences < min_pairs) {
    return Rejected(MatchTermination::kTooFewCorrespondences,
                    std::to_string(pairs.pairs.size()) + " mutual descriptor pairs", constraint);
  }
  // Step 5b: robust SVD first guess, drawn from a generator seeded by the
  // match's own sizes: successive matches draw different samples, and a
  // match repeated on the same data draws the same ones.
  std::seed_seq seed{options_.random_seed, static_cast<std::uint64_t>(scan.features.size()),
                     static_cast<std::uint64_t>(pairs.window.size()), static_cast<std::uint64_t>(pairs.pairs.size())};
  std::mt19937_64 rng(seed);
  const RansacResult ransac =
      EstimateRigidTransformRansac(pairs.scan_points, pairs.landmark_points, options_.ransac, rng);
  t.svd_ms = watch.Lap();
  constraint.num_ransac_inliers = static_cast<int>(ransac.inliers.size());
  if (ransac.termination != RansacTermination::kConverged) {
    return Rejected(MatchTermination::kRansacFailed,
                    std::string("ransac: ") + RansacTerminationName(ransac.termination) + ", " +
                        std::to_string(ransac.inliers.size()) + " inliers",
                    constraint);
  }
  // Steps 5c and 6: ICP refinement, gates, information matrix.
  Refine(scan, pairs, ransac.inliers, ransac.T_target_source, &constraint);
  t.icp_ms = watch.Lap();
  return constraint;
}

}  // namespace cmap::matching
