// Scores of a team map against ground truth (issue 13): elevation error and
// coverage against the true terrain, and the reference box fitted in the
// global cloud against the true box.
//
// Pure functions of their inputs; thread-safe. Degenerate inputs (nothing in
// common, no points near the box) are failures returned as values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "common/status.h"
#include "map/elevation_map.h"

namespace cmap::map {

// An estimate's heights against the truth's, over the compared cells.
struct ElevationComparison {
  double rmse_m = 0.0;
  double mean_error_m = 0.0;  // mean of estimate - truth: a bias
  double max_abs_error_m = 0.0;
  int cells_compared = 0;        // truth cells observed by every estimate (and in the mask)
  int truth_cells = 0;           // the truth's footprint: its observed cells (in the mask)
  double coverage = 0.0;         // truth cells this estimate observes / truth_cells
  double common_coverage = 0.0;  // cells_compared / truth_cells
};

// Compares each estimate with `truth` over the truth's observed cells (at
// their centres, so the grids' cell sizes and origins may differ) that every
// estimate observes, so that several maps (built at ground-truth, odometry and
// optimised poses) are scored on the same cells. `mask`, when given, is in the
// truth's cells (size_x x size_y) and keeps only its true cells. Results are
// in the order of `estimates`. Fails with INVALID_ARGUMENT on no or a null
// estimate or a mask of another size, FAILED_PRECONDITION when the truth has
// no observed cell or no cell is observed by all.
StatusOr<std::vector<ElevationComparison>> CompareElevation(
    std::span<const ElevationGrid* const> estimates, const ElevationGrid& truth,
    const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>* mask = nullptr);
// One estimate: the same with a single map.
StatusOr<ElevationComparison> CompareElevation(
    const ElevationGrid& estimate, const ElevationGrid& truth,
    const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>* mask = nullptr);

// A box standing on the ground in the world frame: its volume's centre, its
// yaw about world z (rad) and its size along its own x, y, z (m).
struct Box {
  Eigen::Vector3d centre_in_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();

  // Bottom face first (counter-clockwise from (-x, -y) in the box frame), then the top.
  std::array<Eigen::Vector3d, 8> Corners() const;
};

// Where to look for the box, and the ground under it.
struct BoxPrior {
  Eigen::Vector2d centre_xy_in_world = Eigen::Vector2d::Zero();
  double search_radius_m = 1.5;  // horizontal, about the centre; must hold the whole box
  // Known ground height; else a plane fitted to the ring of points just
  // outside the search radius.
  std::optional<double> ground_height_m;
};

struct BoxFitOptions {
  double min_height_above_ground_m = 0.05;  // lower points are ground
  double ground_ring_width_m = 1.0;         // the ring the ground plane is fitted to
  double trim_fraction = 0.01;              // of box points, ignored at each extreme
  double wall_band_m = 0.05;                // a side is the median of the points this near it
  double wall_search_m = 0.3;  // inwards from a trimmed extreme, where a face's dense start is sought
  double yaw_step_rad = 0.5 * 3.14159265358979 / 180;  // coarse search step, then refined
  int min_box_points = 20;
  int min_ground_points = 10;

  bool IsValid(std::string* why) const;
};

struct BoxFit {
  Box box;                       // yaw in [0, pi/2)
  double ground_height_m = 0.0;  // at the box's centre
  int box_points = 0;
  int ground_points = 0;  // in the ring (0 when the ground height was given)
};

// Step 1: the ground (given, or a least-squares plane through the ring with
// one refit without the points beyond 2.5 rms); step 2: the box points, those
// within the search radius at least min_height_above_ground_m above the
// ground; step 3: the yaw of the smallest-area trimmed rectangle in x-y (a
// search in yaw_step_rad steps over [0, pi/2), refined tenfold about the
// best); step 4: each face (the four sides and the top) where the points'
// weight first reaches half its densest 1 cm (smoothed over 5 cm) within
// wall_search_m inwards of its trimmed extreme, then at the median of the
// points within wall_band_m of there; the size in z from the ground under the
// fitted centre to the top. Quantiles and medians are weighted.
//
// `point_weights` (empty: 1 each; else one per column, > 0, a point of
// weight <= 0 is skipped) is how many points each one stands for: give a
// VoxelCloud's point_count. Unweighted, a voxel cloud lets a few sparse,
// noisy returns (far lidar rings, stereo depth noise growing with range^2)
// fill as many voxels around the box as its dense walls do; on lunar_team
// they were 45 % of the voxels about the box and made it 0.53 m too large at
// ground-truth poses. Fails (FAILED_PRECONDITION) with fewer than
// min_box_points box points or min_ground_points ring points, and with
// INVALID_ARGUMENT on invalid options, a non-positive search radius or
// weights of another count than the points.
StatusOr<BoxFit> FitReferenceBox(const Eigen::Matrix3Xf& points_in_world, const BoxPrior& prior,
                                 const BoxFitOptions& options = {},
                                 std::span<const int> point_weights = {});

struct BoxError {
  Eigen::Vector3d size_error_m = Eigen::Vector3d::Zero();  // estimate - truth, per side
  double max_abs_size_error_m = 0.0;
  double max_corner_error_m = 0.0;
  double mean_corner_error_m = 0.0;
  double centre_error_m = 0.0;
  double yaw_error_rad = 0.0;  // in [0, pi/4]
};

// A box is the same box turned by a quarter turn with x and y sizes swapped:
// the estimate is compared in the one of its four descriptions whose yaw is
// nearest the truth's, corner by corner.
BoxError CompareBoxes(const Box& estimate, const Box& truth);

}  // namespace cmap::map
