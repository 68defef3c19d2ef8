// Accuracy of the pipeline on a registration pair under random re-posings,
// the protocol of issue 6: the source scan is moved by a seeded random rigid
// transform (rotation angle uniform in [min, max] about a uniform random axis,
// translation of uniform length in [min, max] in a uniform random direction),
// then registered against the target with no usable pose guess; the estimate
// is compared with reference_T_target_source * perturbation^-1.
//
// The sensor origin moves with the points, so normals stay oriented as the
// sensor saw them. Used by tests/matching/registration_pairs_test.cpp and
// `cmap bench match`; deterministic for a given seed.
#pragma once

#include <cstdint>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "matching/options.h"
#include "matching/submap_matcher.h"
#include "matching/types.h"

namespace cmap::matching {

struct ReposeOptions {
  int trials = 20;
  std::uint64_t seed = 1;
  double min_rotation_deg = 10.0;
  double max_rotation_deg = 45.0;
  double min_translation_m = 0.5;
  double max_translation_m = 3.0;
  // Success: accepted, and within both tolerances of the reference.
  double max_rotation_error_deg = 2.0;
  double max_translation_error_m = 0.05;
};

struct ReposeTrial {
  Pose3 perturbation;          // applied to the source: source' = perturbation * source
  MatchConstraint constraint;  // termination kInvalidInput if feature extraction failed
  std::string feature_error;   // non-empty when the re-posed source had no features
  StageTimings timings;
  double rotation_error_deg = 0.0;
  double translation_error_m = 0.0;
  bool success = false;
};

struct ReposeSummary {
  std::vector<ReposeTrial> trials;
  int successes = 0;
  double median_rotation_error_deg = 0.0;
  double median_translation_error_m = 0.0;
  StageTimings target_timings;  // feature extraction of the target, once
};

// The perturbation of trial `index` (a pure function of options.seed and index).
Pose3 ReposePerturbation(const ReposeOptions& options, int index);

// Builds a matcher from `matching`, stores the target as keyframe 0 at the ENU
// origin, then runs options.trials re-posed copies of the source through
// ExtractFeatures and Match (pose guess: identity). Fails only when the
// options are invalid or the target yields no features.
StatusOr<ReposeSummary> RunReposeTrials(const PointCloud& source, const PointCloud& target,
                                        const Pose3& reference_T_target_source,
                                        const MatchingOptions& matching,
                                        const ReposeOptions& options);

}  // namespace cmap::matching
