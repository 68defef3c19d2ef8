// Step 5a of the pipeline: descriptor correspondences between a scan's
// keypoints and the landmarks in the search window.
//
// Each scan keypoint is paired with its nearest landmark in descriptor space
// (L2 on unit-norm descriptors); with mutual_check, a pair survives only if the
// landmark's nearest scan keypoint is that keypoint too (a cheap, parameter-free
// outlier filter that typically removes most wrong pairs before RANSAC).
// Pure functions; thread-safe.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "matching/options.h"

namespace cmap::matching {

// A read-only view of `rows` descriptors of `dim` floats each, row-major.
// The caller owns the data and keeps it alive for the call.
struct DescriptorRows {
  const float* data = nullptr;
  int rows = 0;
  int dim = 0;
};

struct NearestRow {
  int index = -1;  // -1 when the other side is empty
  float distance = 0.0f;
};

struct Correspondence {
  int source = -1;  // row of the scan's descriptors
  int target = -1;  // row of the landmark descriptors
  float descriptor_distance = 0.0f;
};

// For each row of `a`, its nearest row of `b` (ties: the lowest index), and
// for each row of `b`, its nearest row of `a`. Both views must have the same
// dim (a programmer error otherwise).
void NearestRowsBothWays(const DescriptorRows& a, const DescriptorRows& b,
                         std::vector<NearestRow>* a_to_b, std::vector<NearestRow>* b_to_a);

// Pairs (i, a_to_b[i]) with distance <= max_descriptor_distance and, when
// mutual_check, b_to_a[a_to_b[i]] == i. Ordered by source row.
std::vector<Correspondence> SelectCorrespondences(const std::vector<NearestRow>& a_to_b,
                                                  const std::vector<NearestRow>& b_to_a,
                                                  const CorrespondenceOptions& options);

// NearestRowsBothWays then SelectCorrespondences. Empty when either side is.
std::vector<Correspondence> MatchDescriptors(const DescriptorRows& source,
                                             const DescriptorRows& target,
                                             const CorrespondenceOptions& options);

// Guided matching: as MatchDescriptors, but (i, j) is a candidate only when
// source_in_frame[i] and target_in_frame[j] (both placed in one frame by the
// caller's prior) lie within radius_m; both directions of the mutual check
// see only candidates. A row with no candidate has no pair. The position
// vectors must have source.rows and target.rows entries (a programmer error
// otherwise).
std::vector<Correspondence> MatchDescriptorsNearPrior(const DescriptorRows& source,
                                                      const std::vector<Eigen::Vector3d>& source_in_frame,
                                                      const DescriptorRows& target,
                                                      const std::vector<Eigen::Vector3d>& target_in_frame,
                                                      double radius_m, const CorrespondenceOptions& options);

}  // namespace cmap::matching
