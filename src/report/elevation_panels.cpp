#include "report/elevation_panels.h"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <filesystem>
#include <limits>

#include "map/map_io.h"

namespace cmap::report {
namespace {

namespace fs = std::filesystem;

// Means of a k x k block's observed cells into (cx, cy) of `coarse`.
void AverageBlock(const map::ElevationGrid& fine, int k, int cx, int cy, map::ElevationGrid* coarse) {
  double height = 0.0, variance = 0.0;
  int observed = 0, count = 0;
  for (int ix = cx * k; ix < std::min(fine.size_x(), (cx + 1) * k); ++ix) {
    for (int iy = cy * k; iy < std::min(fine.size_y(), (cy + 1) * k); ++iy) {
      if (!fine.observed(ix, iy)) continue;
      height += fine.height_m(ix, iy);
      variance += std::isfinite(fine.variance_m2(ix, iy)) ? fine.variance_m2(ix, iy) : 0.0f;
      count += fine.count.size() ? fine.count(ix, iy) : 0;
      ++observed;
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  coarse->height_m(cx, cy) = observed ? static_cast<float>(height / observed) : nan;
  coarse->variance_m2(cx, cy) = observed ? static_cast<float>(variance / observed) : nan;
  coarse->count(cx, cy) = count;
}

// Height minus the truth's at each cell centre, and its RMSE.
void ScoreAgainstTruth(const map::ElevationGrid& truth, ElevationLayer* layer) {
  const map::ElevationGrid& g = layer->grid;
  Eigen::MatrixXf error = Eigen::MatrixXf::Constant(g.size_x(), g.size_y(), std::numeric_limits<float>::quiet_NaN());
  double sum_sq = 0.0;
  int n = 0;
  for (int ix = 0; ix < g.size_x(); ++ix) {
    for (int iy = 0; iy < g.size_y(); ++iy) {
      if (!g.observed(ix, iy)) continue;
      const auto h = truth.HeightAt(g.CellCentre(ix, iy));
      if (!h) continue;
      error(ix, iy) = static_cast<float>(g.height_m(ix, iy) - *h);
      sum_sq += static_cast<double>(error(ix, iy)) * error(ix, iy);
      ++n;
    }
  }
  layer->error_m = std::move(error);
  layer->error_cells = n;
  layer->error_rmse_m = n ? std::sqrt(sum_sq / n) : 0.0;
}

}  // namespace

map::ElevationGrid Coarsen(const map::ElevationGrid& grid, int max_side_cells) {
  assert(max_side_cells >= 1);
  const int side = std::max(grid.size_x(), grid.size_y());
  const int k = std::max(1, (side + max_side_cells - 1) / max_side_cells);
  map::ElevationGrid coarse;
  coarse.cell_size_m = grid.cell_size_m * k;
  coarse.x_min_m = grid.x_min_m;
  coarse.y_min_m = grid.y_min_m;
  coarse.frame = grid.frame;
  const int nx = (grid.size_x() + k - 1) / k, ny = (grid.size_y() + k - 1) / k;
  coarse.height_m.resize(nx, ny);
  coarse.variance_m2.resize(nx, ny);
  coarse.count.resize(nx, ny);
  for (int cx = 0; cx < nx; ++cx) {
    for (int cy = 0; cy < ny; ++cy) AverageBlock(grid, k, cx, cy, &coarse);
  }
  return coarse;
}

ElevationPanels LoadElevationPanels(const std::string& map_dir, const std::string& truth_path,
                                    int max_side_cells) {
  ElevationPanels panels;
  std::optional<map::ElevationGrid> truth;
  if (truth_path.empty()) {
    panels.notes.push_back("the dataset has no ground-truth terrain: the elevation is not scored");
  } else if (auto t = map::ReadElevationGeoTiff(truth_path); t.ok()) {
    truth = std::move(*t);
  } else {
    panels.notes.push_back("ground-truth terrain unreadable: " + t.status().message());
  }
  const std::pair<const char*, const char*> files[] = {{"elevation.tif", "optimised poses"},
                                                       {"elevation_odometry.tif", "odometry poses"}};
  for (const auto& [file, label] : files) {
    const fs::path path = fs::path(map_dir) / file;
    if (map_dir.empty() || !fs::exists(path)) {
      panels.notes.push_back(fmt::format("no elevation map at {} ({}): absent from this run",
                                         map_dir.empty() ? file : path.string(), label));
      continue;
    }
    auto grid = map::ReadElevationGeoTiff(path.string());
    if (!grid.ok()) {
      panels.notes.push_back(fmt::format("{} unreadable: {}", path.string(), grid.status().message()));
      continue;
    }
    ElevationLayer layer{label, Coarsen(*grid, max_side_cells), std::nullopt, 0.0, 0};
    if (truth) ScoreAgainstTruth(*truth, &layer);
    panels.layers.push_back(std::move(layer));
  }
  return panels;
}

}  // namespace cmap::report
