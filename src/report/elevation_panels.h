// The report's elevation figures: the map's elevation at the optimised poses
// and, when the run wrote it, at the odometry poses, each with its error
// against the dataset's ground-truth terrain, coarsened for a figure.
//
// Files (map/map_io.h conventions): MAP_DIR/elevation.tif (optimised poses),
// MAP_DIR/elevation_odometry.tif (odometry poses; optional), and the
// dataset's groundtruth_elevation GeoTIFF. Coarsening: blocks of k x k cells
// averaged over their observed cells, k the smallest integer that brings
// both sides to at most max_side_cells. Error of a coarse cell: its height
// minus the ground truth's at its centre (NaN where either is unobserved).
// Pure functions plus the file system; thread-safe.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "map/elevation_map.h"

namespace cmap::report {

struct ElevationLayer {
  std::string label;                       // "optimised poses", "odometry poses"
  map::ElevationGrid grid;                 // coarsened
  std::optional<Eigen::MatrixXf> error_m;  // (ix, iy) like grid; without ground truth: none
  double error_rmse_m = 0.0;               // over cells with an error; 0 without
  int error_cells = 0;
};

struct ElevationPanels {
  std::vector<ElevationLayer> layers;  // in the order above; absent files are left out
  std::vector<std::string> notes;      // what is absent or unreadable, for the reader
};

// `map_dir` empty or without elevation.tif: no layers and a note saying so;
// `truth_path` empty: layers without errors and a note. A file that exists
// but cannot be read is a note naming it (the report goes on without it).
// Requires max_side_cells >= 1 (checked).
ElevationPanels LoadElevationPanels(const std::string& map_dir, const std::string& truth_path,
                                    int max_side_cells);

// The coarsening above (exposed for its test). count and variance are
// carried as the block's sum and mean.
map::ElevationGrid Coarsen(const map::ElevationGrid& grid, int max_side_cells);

}  // namespace cmap::report
