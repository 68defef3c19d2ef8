// ElevationMap: the team's 2.5-D terrain map, fused as elevation mapping does
// (Fankhauser et al., "Robot-Centric Elevation Mapping with Uncertainty
// Estimates", CLAWAR 2014; "Probabilistic Terrain Mapping for Mobile Robots
// with Uncertain Localization", RA-L 2018).
//
// A grid of cell_size_m square cells in the world frame's x-y plane (ENU in
// a team; cell (i, j) covers x in [i c, (i+1) c), y in [j c, (j+1) c)); each
// cell holds a height (m, world z), its variance (m^2) and how many points
// were fused into it. Per point of a placed chunk:
//  1. Measurement: its world height z, with variance
//       sigma_h^2 = e_z^T R Sigma_sensor R^T e_z + sigma_pose_z^2 + sigma_tilt^2 rho^2,
//     Sigma_sensor = sigma_r^2 u u^T + sigma_l^2 (I - u u^T) about the beam
//     direction u from the sensor origin, sigma_r = range_sigma_m +
//     range_sigma_per_m * range (along the beam), sigma_l = beam_sigma_rad *
//     range (across it), rho the point's horizontal distance from the keyframe
//     origin (a tilt error moves it by rho * angle). The last two terms only
//     when the chunk's pose uncertainty is given (the paper's Sigma_q term).
//  2. Gate: with innovation v = z - h and S = sigma_cell^2 + sigma_h^2, a point
//     with v^2 / S > mahalanobis_gate^2 is rejected and counted (a spike).
//  3. Fusion: the 1-D Kalman update h += K v, sigma_cell^2 *= (1 - K),
//     K = sigma_cell^2 / S. An unobserved cell takes the first measurement.
// Repeated disagreement (our choice, where elevation_mapping adds a constant
// multi_height_noise per rejected point): each rejected point adds
// disagreement_variance_gain * v^2 to the cell's variance, so a cell that keeps
// being contradicted (the terrain changed, or its first point was a spike)
// opens its gate after a few points, while one spike on a well-observed cell
// costs it only variance that the next agreeing points take back. A constant
// small enough not to blur good cells needs hundreds of points to follow a
// 0.5 m change.
//
// Kalman fusion cannot be undone point by point, so when poses move the map is
// rebuilt from its chunks (Rebuild); the result depends on the order of the
// chunks, which Rebuild takes as given (VoxelMap::PlacedChunks gives key order).
//
// Inputs are validated (ValidateMapChunk, unit quaternions); a refused call is
// counted in rejections() and leaves the map unchanged. Not thread-safe: one
// writer; const members may run concurrently with each other.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common/status.h"
#include "map/map_chunk.h"

namespace cmap::map {

struct ElevationMapOptions {
  double cell_size_m = 0.2;
  // Sensor model, ranges from the sensor origin in metres (see the file comment).
  double range_sigma_m = 0.02;
  double range_sigma_per_m = 0.001;
  double beam_sigma_rad = 0.003;
  double min_range_m = 0.5;   // nearer points are the robot's own body
  double max_range_m = 40.0;  // further points are skipped and counted
  double mahalanobis_gate = 2.5;
  double disagreement_variance_gain = 0.05;
  MapChunkLimits limits;  // what AddChunk and Rebuild accept

  bool IsValid(std::string* why) const;
};

// One cell of the map: height and variance in the world frame, points fused.
struct ElevationCell {
  double height_m = 0.0;
  double variance_m2 = 0.0;
  int count = 0;
};

// A dense, regular height raster in the world x-y plane: the exchange type of
// maps, files (map_io.h) and scores (map_metrics.h). Cell (ix, iy) covers
// x in [x_min_m + ix c, x_min_m + (ix + 1) c), y in [y_min_m + iy c, ...):
// ix grows east, iy north. Unobserved cells hold NaN height and variance.
struct ElevationGrid {
  double cell_size_m = 0.2;
  double x_min_m = 0.0;         // west edge of column ix = 0
  double y_min_m = 0.0;         // south edge of row iy = 0
  Eigen::MatrixXf height_m;     // (ix, iy), metres
  Eigen::MatrixXf variance_m2;  // (ix, iy), square metres
  Eigen::MatrixXi count;        // (ix, iy), points fused; all 0 when read from a file
  std::string frame = "world";  // the frame heights and x-y are in

  int size_x() const { return static_cast<int>(height_m.rows()); }
  int size_y() const { return static_cast<int>(height_m.cols()); }
  bool observed(int ix, int iy) const { return std::isfinite(height_m(ix, iy)); }
  int num_observed() const;
  Eigen::Vector2d CellCentre(int ix, int iy) const;
  // The cell holding world point (x, y); nullopt outside the grid.
  std::optional<Eigen::Vector2i> CellOf(const Eigen::Vector2d& xy) const;
  // The height of the cell holding (x, y); nullopt outside or unobserved.
  std::optional<double> HeightAt(const Eigen::Vector2d& xy) const;
};

// Points seen by the map since it was created or last rebuilt.
struct FusionCounts {
  std::int64_t fused = 0;         // entered a cell
  std::int64_t gated = 0;         // rejected by the Mahalanobis gate
  std::int64_t out_of_range = 0;  // outside [min_range_m, max_range_m] of the sensor
};

class ElevationMap {
 public:
  // Fails with INVALID_ARGUMENT naming the field when options are invalid.
  static StatusOr<ElevationMap> Create(const ElevationMapOptions& options);

  ElevationMap(ElevationMap&&) noexcept;
  ElevationMap& operator=(ElevationMap&&) noexcept;
  ~ElevationMap();

  // Fuses the points of one placed chunk (steps 1-3). The chunk is read, not
  // kept. Refused, counted and without effect when the chunk pointer is null
  // or the chunk fails ValidateMapChunk (its reason), or when the pose, the
  // sensor position or the pose uncertainty is not finite (kInvalidPose).
  Status AddChunk(const PlacedChunk& placed);

  // Clears the map and fuses `chunks` in the given order. Every chunk is
  // validated first: when one fails, it is counted, its error returned, and the
  // map is unchanged (not cleared).
  Status Rebuild(std::span<const PlacedChunk> chunks);

  // The cell holding world point (x, y); nullopt when unobserved.
  std::optional<ElevationCell> CellAt(const Eigen::Vector2d& xy) const;
  int num_cells() const;  // observed cells
  // The observed cells as a dense grid over their bounding box, on this map's
  // cell lattice; a 0 x 0 grid when nothing is observed. O(cells).
  ElevationGrid ToGrid(const std::string& frame = "world") const;
  const FusionCounts& fusion_counts() const { return fusion_counts_; }
  const RejectionCounts& rejections() const { return rejections_; }
  const ElevationMapOptions& options() const { return options_; }

 private:
  struct Cells;
  explicit ElevationMap(const ElevationMapOptions& options);
  Status Validate(const PlacedChunk& placed);
  void Fuse(const PlacedChunk& placed);

  ElevationMapOptions options_;
  std::unique_ptr<Cells> cells_;
  FusionCounts fusion_counts_;
  RejectionCounts rejections_;
};

}  // namespace cmap::map
