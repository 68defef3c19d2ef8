// The ground-truth terrain of a simulated run as an elevation grid (issue 13),
// written beside the dataset as groundtruth_elevation.tif so that maps can be
// scored (map/map_metrics.h CompareElevation). Evaluation only, like
// groundtruth.tum: an estimator never reads it.
//
// Each cell holds the height of the scene's top surface at the cell's centre:
// the terrain, or a rock or the reference box where one stands (the surface a
// sensor sees from above, so a map of rocks is not scored as wrong). Sampled
// by a vertical ray cast per cell, exact against the same triangles and solids
// the sensors see. Cells lie on the lattice of map::ElevationMap (cell (i, j)
// covers [i c, (i+1) c) x [j c, (j+1) c)), so a map with the same cell size
// compares cell for cell. Pure functions; thread-safe.
#pragma once

#include <string>

#include "common/status.h"
#include "io/dataset.h"
#include "map/elevation_map.h"
#include "simulation/scene.h"

namespace cmap::sim {

struct GroundTruthElevationOptions {
  double cell_size_m = 0.2;
  // The grid covers the robots' ground-truth positions plus this much on every
  // side (what their sensors can map), clipped to the world.
  double margin_m = 40.0;

  bool IsValid(std::string* why) const;
};

// The top-surface heights over the area `robots` drove (world frame, named
// `frame`); variance 0 and count 0 where observed, NaN off the terrain grid.
// Options must be valid and some robot must have a pose (checked).
map::ElevationGrid SampleGroundTruthElevation(const Scene& scene,
                                              const std::vector<RobotDataset>& robots,
                                              const GroundTruthElevationOptions& options,
                                              const std::string& frame = "world");

}  // namespace cmap::sim
