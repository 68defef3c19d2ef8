// Step 3 of the pipeline: local descriptors at keypoints.
//
// FPFH (Rusu 2009, 33 bins) for XYZ surfaces; colour SHOT (Tombari 2011,
// 1344 values: shape and CIELab colour histograms in a local reference
// frame) for surfaces with colour, as the seed paper does for its stereo
// clouds. Descriptors are computed on the whole surface around each keypoint
// and scaled to unit L2 norm. Pure function; thread-safe.
#pragma once

#include <vector>

#include "common/status.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

// Descriptors at surface.points[keypoint_indices], in the surface's frame.
// A keypoint whose descriptor is non-finite or zero (too few neighbours in
// the radius) is dropped, so the result may hold fewer keypoints than asked.
// INVALID_ARGUMENT for an index out of range or normals that do not match the
// points; an empty index list gives an empty FeatureSet.
StatusOr<FeatureSet> ComputeDescriptors(const SurfaceCloud& surface,
                                        const std::vector<int>& keypoint_indices,
                                        const DescriptorOptions& options);

}  // namespace cmap::matching
