#include "map/elevation_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <unordered_map>

#include "map/internal/grid_index.h"

namespace cmap::map {
namespace {

struct SensorModel {
  double range_sigma_m, range_sigma_per_m, beam_sigma_rad;
  double min_range_sq, max_range_sq;
};

// Step 1's height variance of one point (see the header), nullopt when out of range.
std::optional<double> HeightVariance(const Eigen::Vector3d& p_keyframe,
                                     const Eigen::Vector3d& sensor_in_keyframe,
                                     const Eigen::Vector3d& up_in_keyframe,
                                     const SensorModel& model) {
  const Eigen::Vector3d beam = p_keyframe - sensor_in_keyframe;
  const double range_sq = beam.squaredNorm();
  if (range_sq < model.min_range_sq || range_sq > model.max_range_sq || range_sq == 0.0)
    return std::nullopt;
  const double range = std::sqrt(range_sq);
  const double cos_up = beam.dot(up_in_keyframe) / range;
  const double sigma_r = model.range_sigma_m + model.range_sigma_per_m * range;
  const double sigma_l = model.beam_sigma_rad * range;
  return sigma_r * sigma_r * cos_up * cos_up + sigma_l * sigma_l * (1.0 - cos_up * cos_up);
}

bool IsFinite(const PoseUncertainty& u) {
  return std::isfinite(u.height_variance_m2) && std::isfinite(u.tilt_variance_rad2) &&
         u.height_variance_m2 >= 0.0 && u.tilt_variance_rad2 >= 0.0;
}

}  // namespace

// Cells in square tiles of kTile x kTile, the tiles in a hash map: memory
// grows with the area observed (a far-away chunk costs a tile, not a window
// up to it), and a lookup is one hash per tile change, since a chunk's
// consecutive points mostly share a tile.
struct ElevationMap::Cells {
  static constexpr int kTileShift = 6;
  static constexpr int kTile = 1 << kTileShift;
  using Tile = std::array<ElevationCell, kTile * kTile>;

  double inverse_cell_size = 5.0;
  std::unordered_map<std::uint64_t, std::unique_ptr<Tile>, internal::GridHash> tiles;
  int observed = 0;
  std::uint64_t last_key = 0;
  Tile* last_tile = nullptr;  // null: no tile cached

  static std::uint64_t TileKey(int ix, int iy) {
    return internal::PackCell(ix >> kTileShift, iy >> kTileShift);
  }
  static size_t InTile(int ix, int iy) {
    return static_cast<size_t>(ix & (kTile - 1)) * kTile + (iy & (kTile - 1));
  }
  Eigen::Vector2i Index(double x, double y) const {
    return {static_cast<int>(std::floor(x * inverse_cell_size)),
            static_cast<int>(std::floor(y * inverse_cell_size))};
  }

  ElevationCell& At(double x, double y) {
    const Eigen::Vector2i i = Index(x, y);
    const std::uint64_t key = TileKey(i.x(), i.y());
    if (key != last_key || !last_tile) {  // ~0 is a real key: tile (-1, -1)
      std::unique_ptr<Tile>& tile = tiles[key];
      if (!tile) tile = std::make_unique<Tile>();
      last_key = key, last_tile = tile.get();
    }
    return (*last_tile)[InTile(i.x(), i.y())];
  }

  const ElevationCell* Find(double x, double y) const {
    const Eigen::Vector2i i = Index(x, y);
    auto it = tiles.find(TileKey(i.x(), i.y()));
    if (it == tiles.end()) return nullptr;
    const ElevationCell& c = (*it->second)[InTile(i.x(), i.y())];
    return c.count > 0 ? &c : nullptr;
  }

  // Every observed cell with its lattice index, in no particular order.
  template <typename F>
  void ForEach(F&& f) const {
    for (const auto& [key, tile] : tiles) {
      const int tx = internal::CellX(key) * kTile, ty = internal::CellY(key) * kTile;
      for (int i = 0; i < kTile; ++i)
        for (int j = 0; j < kTile; ++j)
          if ((*tile)[InTile(i, j)].count > 0) f(tx + i, ty + j, (*tile)[InTile(i, j)]);
    }
  }

  void Clear() {
    tiles.clear();
    observed = 0;
    last_key = 0, last_tile = nullptr;
  }
};

bool ElevationMapOptions::IsValid(std::string* why) const {
  std::string message;
  if (!(cell_size_m >= 0.01 && cell_size_m <= 100.0))
    message = "elevation.cell_size_m must be in [0.01, 100]";
  else if (!(range_sigma_m > 0.0))
    message = "elevation.range_sigma_m must be > 0";
  else if (!(range_sigma_per_m >= 0.0))
    message = "elevation.range_sigma_per_m must be >= 0";
  else if (!(beam_sigma_rad >= 0.0))
    message = "elevation.beam_sigma_rad must be >= 0";
  else if (!(min_range_m >= 0.0))
    message = "elevation.min_range_m must be >= 0";
  else if (!(max_range_m > min_range_m))
    message = "elevation.max_range_m must exceed min_range_m";
  else if (!(mahalanobis_gate > 0.0))
    message = "elevation.mahalanobis_gate must be > 0";
  else if (!(disagreement_variance_gain >= 0.0))
    message = "elevation.disagreement_variance_gain must be >= 0";
  else if (!limits.IsValid(&message))
    message = "elevation." + message;
  if (why) *why = message;
  return message.empty();
}

int ElevationGrid::num_observed() const {
  return static_cast<int>(height_m.array().isFinite().count());
}

Eigen::Vector2d ElevationGrid::CellCentre(int ix, int iy) const {
  return {x_min_m + (ix + 0.5) * cell_size_m, y_min_m + (iy + 0.5) * cell_size_m};
}

std::optional<Eigen::Vector2i> ElevationGrid::CellOf(const Eigen::Vector2d& xy) const {
  const double fx = std::floor((xy.x() - x_min_m) / cell_size_m);
  const double fy = std::floor((xy.y() - y_min_m) / cell_size_m);
  if (!(fx >= 0 && fy >= 0 && fx < size_x() && fy < size_y())) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(fx), static_cast<int>(fy));
}

std::optional<double> ElevationGrid::HeightAt(const Eigen::Vector2d& xy) const {
  const auto cell = CellOf(xy);
  if (!cell || !observed(cell->x(), cell->y())) return std::nullopt;
  return height_m(cell->x(), cell->y());
}

StatusOr<ElevationMap> ElevationMap::Create(const ElevationMapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  return ElevationMap(options);
}

ElevationMap::ElevationMap(const ElevationMapOptions& options)
    : options_(options), cells_(std::make_unique<Cells>()) {
  cells_->inverse_cell_size = 1.0 / options.cell_size_m;
}
ElevationMap::ElevationMap(ElevationMap&&) noexcept = default;
ElevationMap& ElevationMap::operator=(ElevationMap&&) noexcept = default;
ElevationMap::~ElevationMap() = default;

Status ElevationMap::Validate(const PlacedChunk& placed) {
  if (!placed.chunk) {
    rejections_.Add(MapRejection::kEmpty);
    return InvalidArgument(fmt::format("{}: null chunk", MapRejectionName(MapRejection::kEmpty)));
  }
  MapRejection reason;
  if (Status s = ValidateMapChunk(*placed.chunk, options_.limits, &reason); !s.ok()) {
    rejections_.Add(reason);
    return s;
  }
  const std::string name = KeyToString(placed.chunk->keyframe);
  Status s = ValidatePose(placed.T_world_keyframe, "T_world_keyframe of " + name);
  if (s.ok() && !placed.sensor_in_keyframe.allFinite()) {
    s = InvalidArgument(fmt::format("{}: sensor_in_keyframe of {} is not finite",
                                    MapRejectionName(MapRejection::kInvalidPose), name));
  }
  if (s.ok() && placed.pose_uncertainty && !IsFinite(*placed.pose_uncertainty)) {
    s = InvalidArgument(fmt::format("{}: pose uncertainty of {} is negative or not finite",
                                    MapRejectionName(MapRejection::kInvalidPose), name));
  }
  if (!s.ok()) rejections_.Add(MapRejection::kInvalidPose);
  return s;
}

void ElevationMap::Fuse(const PlacedChunk& placed) {
  const Eigen::Matrix3d R = placed.T_world_keyframe.R();
  const Eigen::Vector3d& t = placed.T_world_keyframe.translation;
  const Eigen::Vector3d up_in_keyframe = R.row(2).transpose();
  const SensorModel model{options_.range_sigma_m, options_.range_sigma_per_m,
                          options_.beam_sigma_rad, options_.min_range_m * options_.min_range_m,
                          options_.max_range_m * options_.max_range_m};
  const PoseUncertainty pose = placed.pose_uncertainty.value_or(PoseUncertainty{});
  const double gate_sq = options_.mahalanobis_gate * options_.mahalanobis_gate;
  const Eigen::Matrix3Xf& points = placed.chunk->points_in_keyframe;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d p_keyframe = points.col(i).cast<double>();
    // Step 1: the measurement and its variance.
    const auto sensor_variance =
        HeightVariance(p_keyframe, placed.sensor_in_keyframe, up_in_keyframe, model);
    if (!sensor_variance) {
      ++fusion_counts_.out_of_range;
      continue;
    }
    const Eigen::Vector3d p = R * p_keyframe + t;
    const double variance = *sensor_variance + pose.height_variance_m2 +
                            pose.tilt_variance_rad2 * (p - t).head<2>().squaredNorm();
    ElevationCell& cell = cells_->At(p.x(), p.y());
    if (cell.count == 0) {
      cell = {p.z(), variance, 1};
      ++cells_->observed;
      ++fusion_counts_.fused;
      continue;
    }
    // Step 2: the Mahalanobis gate; a contradicted cell grows less certain.
    const double innovation = p.z() - cell.height_m;
    const double S = cell.variance_m2 + variance;
    if (innovation * innovation > gate_sq * S) {
      cell.variance_m2 += options_.disagreement_variance_gain * innovation * innovation;
      ++fusion_counts_.gated;
      continue;
    }
    // Step 3: the 1-D Kalman update.
    const double K = cell.variance_m2 / S;
    cell.height_m += K * innovation;
    cell.variance_m2 *= (1.0 - K);
    ++cell.count;
    ++fusion_counts_.fused;
  }
}

Status ElevationMap::AddChunk(const PlacedChunk& placed) {
  CMAP_RETURN_IF_ERROR(Validate(placed));
  Fuse(placed);
  return Status::Ok();
}

Status ElevationMap::Rebuild(std::span<const PlacedChunk> chunks) {
  for (const auto& placed : chunks) CMAP_RETURN_IF_ERROR(Validate(placed));
  cells_->Clear();
  fusion_counts_ = {};
  for (const auto& placed : chunks) Fuse(placed);
  return Status::Ok();
}

std::optional<ElevationCell> ElevationMap::CellAt(const Eigen::Vector2d& xy) const {
  const ElevationCell* cell = cells_->Find(xy.x(), xy.y());
  if (!cell) return std::nullopt;
  return *cell;
}

int ElevationMap::num_cells() const { return cells_->observed; }

ElevationGrid ElevationMap::ToGrid(const std::string& frame) const {
  ElevationGrid grid;
  grid.cell_size_m = options_.cell_size_m;
  grid.frame = frame;
  if (cells_->observed == 0) return grid;
  int min_x = std::numeric_limits<int>::max(), min_y = min_x;
  int max_x = std::numeric_limits<int>::min(), max_y = max_x;
  cells_->ForEach([&](int ix, int iy, const ElevationCell&) {
    min_x = std::min(min_x, ix), max_x = std::max(max_x, ix);
    min_y = std::min(min_y, iy), max_y = std::max(max_y, iy);
  });
  grid.x_min_m = min_x * options_.cell_size_m;
  grid.y_min_m = min_y * options_.cell_size_m;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  grid.height_m.setConstant(max_x - min_x + 1, max_y - min_y + 1, nan);
  grid.variance_m2.setConstant(grid.size_x(), grid.size_y(), nan);
  grid.count.setZero(grid.size_x(), grid.size_y());
  cells_->ForEach([&](int ix, int iy, const ElevationCell& cell) {
    grid.height_m(ix - min_x, iy - min_y) = static_cast<float>(cell.height_m);
    grid.variance_m2(ix - min_x, iy - min_y) = static_cast<float>(cell.variance_m2);
    grid.count(ix - min_x, iy - min_y) = cell.count;
  });
  return grid;
}

}  // namespace cmap::map
