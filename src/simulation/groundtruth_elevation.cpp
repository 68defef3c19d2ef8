#include "simulation/groundtruth_elevation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace cmap::sim {
namespace {

// The x-y bounds of every ground-truth position, padded, clipped to the terrain.
Eigen::AlignedBox2d DrivenArea(const Scene& scene, const std::vector<RobotDataset>& robots,
                               double margin_m) {
  Eigen::AlignedBox2d area;
  for (const RobotDataset& r : robots) {
    for (const StampedPose& p : r.groundtruth) area.extend(p.T_world_body.translation.head<2>());
  }
  assert(!area.isEmpty());
  const Heightfield& h = scene.terrain();
  const Eigen::AlignedBox2d world(Eigen::Vector2d(h.VertexX(0), h.VertexY(0)),
                                  Eigen::Vector2d(h.VertexX(h.cells_x), h.VertexY(h.cells_y)));
  const Eigen::Vector2d pad = Eigen::Vector2d::Constant(margin_m);
  return Eigen::AlignedBox2d(area.min() - pad, area.max() + pad).intersection(world);
}

// Above every surface of the scene (terrain and solids), and the ray length
// that reaches below all of them from there.
struct VerticalRay {
  float top_m = 0.0f;
  float length_m = 0.0f;
};

VerticalRay SpanOf(const Scene& scene) {
  const auto& heights = scene.terrain().heights_m;
  float low = *std::min_element(heights.begin(), heights.end());
  float high = *std::max_element(heights.begin(), heights.end());
  for (const Solid& s : scene.solids()) {
    high = std::max(high, s.Bounds().max().z());
    low = std::min(low, s.Bounds().min().z());
  }
  return {high + 1.0f, high - low + 2.0f};
}

}  // namespace

bool GroundTruthElevationOptions::IsValid(std::string* why) const {
  if (!(cell_size_m >= 0.01 && cell_size_m <= 10.0)) {
    if (why)
      *why = fmt::format("groundtruth elevation cell_size_m {} not in [0.01, 10]", cell_size_m);
    return false;
  }
  if (!(margin_m >= 0.0 && std::isfinite(margin_m))) {
    if (why) *why = fmt::format("groundtruth elevation margin_m {} must be >= 0", margin_m);
    return false;
  }
  return true;
}

map::ElevationGrid SampleGroundTruthElevation(const Scene& scene,
                                              const std::vector<RobotDataset>& robots,
                                              const GroundTruthElevationOptions& options,
                                              const std::string& frame) {
  assert(options.IsValid(nullptr));
  const double c = options.cell_size_m;
  const Eigen::AlignedBox2d area = DrivenArea(scene, robots, options.margin_m);
  // On the ElevationMap lattice: whole cells from a multiple of c.
  const Eigen::Vector2d lo = (area.min() / c).array().floor() * c;
  const Eigen::Vector2i cells = ((area.max() - lo) / c).array().ceil().cast<int>().max(1);
  map::ElevationGrid grid;
  grid.cell_size_m = c;
  grid.x_min_m = lo.x();
  grid.y_min_m = lo.y();
  grid.frame = frame;
  grid.height_m.setConstant(cells.x(), cells.y(), std::numeric_limits<float>::quiet_NaN());
  grid.variance_m2 = grid.height_m;
  grid.count.setZero(cells.x(), cells.y());
  const VerticalRay span = SpanOf(scene);
  const Eigen::Vector3f down(0.0f, 0.0f, -1.0f);
  for (int iy = 0; iy < cells.y(); ++iy) {
    for (int ix = 0; ix < cells.x(); ++ix) {
      const Eigen::Vector2d xy = grid.CellCentre(ix, iy);
      const Eigen::Vector3f origin(float(xy.x()), float(xy.y()), span.top_m);
      RayHit hit;
      if (!scene.Contains(origin.x(), origin.y()) ||
          !scene.CastRay(origin, down, span.length_m, &hit))
        continue;
      grid.height_m(ix, iy) = hit.point_m.z();
      grid.variance_m2(ix, iy) = 0.0f;
    }
  }
  return grid;
}

}  // namespace cmap::sim
