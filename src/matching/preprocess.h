// Step 1 of the pipeline: filter, voxel-downsample, estimate normals.
//
// Pure functions of their inputs; thread-safe. Every failure is a returned
// Status, never an abort: a scan is data.
#pragma once

#include "common/status.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

// Drops non-finite points and points whose distance to cloud.sensor_origin is
// outside [min_range_m, max_range_m], then keeps the centroid of each occupied
// voxel of edge voxel_size_m (colours averaged). The result is in the input's
// frame and keeps its sensor_origin.
// Fails with INVALID_ARGUMENT when colors is neither empty nor one per point,
// or when the filtered extent is too large for voxel_size_m (PCL's 32-bit
// voxel index would overflow and PCL would silently return the input); with
// FAILED_PRECONDITION when fewer than min_points voxels remain.
StatusOr<PointCloud> FilterAndDownsample(const PointCloud& cloud, const PreprocessOptions& options);

// Fits a plane to the neighbours within normal_radius_m of each point (PCA,
// Rusu 2009) and orients the unit normal towards cloud.sensor_origin. Points
// with fewer than min_normal_neighbors neighbours, or whose neighbourhood is
// a line rather than a surface (min_normal_planarity), are dropped.
// FAILED_PRECONDITION when fewer than min_points points keep a normal.
StatusOr<SurfaceCloud> EstimateNormals(const PointCloud& cloud, const PreprocessOptions& options);

}  // namespace cmap::matching
