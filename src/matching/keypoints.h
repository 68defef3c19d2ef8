// Step 2 of the pipeline: keypoints on a surface cloud.
//
// Harris 3D (Sipiran and Bustos 2011, as PCL implements it: the Harris
// response of the covariance of normals within harris_radius_m, non-maximum
// suppression over the same radius) is the default, as in the seed paper;
// ISS 3D (Zhong 2009) is the option. Pure function; thread-safe.
#pragma once

#include <vector>

#include "common/status.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

// Indices into surface.points of at most max_keypoints keypoints, strongest
// first (Harris response; for ISS, the smallest eigenvalue of the
// neighbourhood scatter). Keypoints are surface points, never interpolated,
// so descriptors can be computed at them on the same surface.
// INVALID_ARGUMENT when surface.normals does not match surface.points;
// FAILED_PRECONDITION when fewer than min_keypoints are found (a flat or
// empty scan).
StatusOr<std::vector<int>> DetectKeypoints(const SurfaceCloud& surface,
                                           const KeypointOptions& options);

}  // namespace cmap::matching
