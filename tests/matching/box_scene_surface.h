// The box scene (synthetic_clouds.h) as the descriptor, keypoint and ICP
// tests take it: sampled at 5 cm, voxelised to 0.1 m, normals from 0.3 m.
#pragma once

#include <gtest/gtest.h>

#include "matching/preprocess.h"
#include "synthetic_clouds.h"

namespace cmap::matching::testing {

inline SurfaceCloud BoxSceneSurface() {
  PreprocessOptions options;
  options.voxel_size_m = 0.1;
  options.normal_radius_m = 0.3;
  const StatusOr<PointCloud> filtered = FilterAndDownsample(MakeBoxScene(0.05f), options);
  EXPECT_TRUE(filtered.ok());
  const StatusOr<SurfaceCloud> surface = EstimateNormals(*filtered, options);
  EXPECT_TRUE(surface.ok());
  return *surface;
}

}  // namespace cmap::matching::testing
