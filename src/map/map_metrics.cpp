#include "map/map_metrics.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace cmap::map {
namespace {

using BoolGrid = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

Status CheckInputs(std::span<const ElevationGrid* const> estimates, const ElevationGrid& truth,
                   const BoolGrid* mask) {
  if (estimates.empty()) return InvalidArgument("no estimate to compare");
  for (const auto* e : estimates)
    if (!e) return InvalidArgument("a null estimate");
  if (mask && (mask->rows() != truth.size_x() || mask->cols() != truth.size_y()))
    return InvalidArgument(fmt::format("mask is {} x {}, truth {} x {}", mask->rows(), mask->cols(),
                                       truth.size_x(), truth.size_y()));
  return Status::Ok();
}

// z = a x + b y + c through (x, y, z) rows, least squares.
Eigen::Vector3d FitPlane(const std::vector<Eigen::Vector3d>& points) {
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd z(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    A.row(i) << points[i].x(), points[i].y(), 1.0;
    z[i] = points[i].z();
  }
  return A.colPivHouseholderQr().solve(z);
}

// Step 1 without a given height: the plane through the ring, refitted once
// without the points beyond 2.5 rms (rocks, the box's own base).
StatusOr<Eigen::Vector3d> GroundPlane(const std::vector<Eigen::Vector3d>& ring,
                                      const BoxFitOptions& options) {
  if (static_cast<int>(ring.size()) < options.min_ground_points)
    return FailedPrecondition(fmt::format("{} ground points in the ring, need {}", ring.size(),
                                          options.min_ground_points));
  Eigen::Vector3d plane = FitPlane(ring);
  double sum_sq = 0.0;
  for (const auto& p : ring)
    sum_sq += std::pow(p.z() - plane.dot(Eigen::Vector3d(p.x(), p.y(), 1)), 2);
  const double gate = 2.5 * std::sqrt(sum_sq / ring.size()) + 1e-9;
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& p : ring)
    if (std::abs(p.z() - plane.dot(Eigen::Vector3d(p.x(), p.y(), 1))) <= gate) inliers.push_back(p);
  if (static_cast<int>(inliers.size()) >= options.min_ground_points) plane = FitPlane(inliers);
  return plane;
}

// Box points relative to the prior centre in x-y, their world heights and
// weights (the points each one stands for).
struct BoxPoints {
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> z;
  std::vector<double> weight;
};

// The weighted q-quantile: the smallest value with at least q of the weight
// at or below it.
double Quantile(const std::vector<double>& values, const std::vector<double>& weights, double q) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a] < values[b]; });
  double total = 0.0;
  for (double w : weights) total += w;
  double below = 0.0;
  for (std::size_t i : order) {
    below += weights[i];
    if (below >= q * total) return values[i];
  }
  return values[order.back()];
}

// The coordinates of `xy` along the axes of a rectangle turned by yaw.
void Project(const std::vector<Eigen::Vector2d>& xy, double yaw, std::vector<double>* u,
             std::vector<double>* v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  u->resize(xy.size()), v->resize(xy.size());
  for (size_t i = 0; i < xy.size(); ++i) {
    (*u)[i] = c * xy[i].x() + s * xy[i].y();
    (*v)[i] = -s * xy[i].x() + c * xy[i].y();
  }
}

// The weighted trimmed extents of the points turned by -yaw: u low, u high, v low, v high.
Eigen::Vector4d TrimmedExtents(const BoxPoints& points, double yaw, double trim) {
  std::vector<double> u, v;
  Project(points.xy, yaw, &u, &v);
  const auto& w = points.weight;
  return {Quantile(u, w, trim), Quantile(u, w, 1 - trim), Quantile(v, w, trim),
          Quantile(v, w, 1 - trim)};
}

double TrimmedArea(const BoxPoints& points, double yaw, double trim) {
  const Eigen::Vector4d e = TrimmedExtents(points, yaw, trim);
  return (e[1] - e[0]) * (e[3] - e[2]);
}

// Step 3: the yaw in [0, pi/2) of the smallest trimmed rectangle.
double SearchYaw(const BoxPoints& points, const BoxFitOptions& options) {
  double best = 0.0, best_area = std::numeric_limits<double>::max();
  const auto consider = [&](double yaw) {
    const double area = TrimmedArea(points, yaw, options.trim_fraction);
    if (area < best_area) best_area = area, best = yaw;
  };
  for (double yaw = 0.0; yaw < M_PI / 2; yaw += options.yaw_step_rad) consider(yaw);
  const double coarse = best;
  for (int k = -10; k <= 10; ++k) consider(coarse + k * options.yaw_step_rad / 10);
  return std::fmod(best + M_PI / 2, M_PI / 2);
}

// Step 4: a face (a side, or the top) seen from outside. Going inwards
// (`inward` +1 or -1) over wall_search_m from the trimmed extreme, the weight
// per 1 cm (smoothed over 5 cm) is histogrammed; the face starts at the first
// bin holding half the largest. Sparse, noisy returns smeared beyond the face
// (far lidar, stereo depth noise) stay below that; a seen face is a spike, an
// unseen one the edge of a flat density. The face is then the weighted median
// of the coordinates within wall_band_m of that bin.
double FaceNear(const std::vector<double>& w, const std::vector<double>& weight, double extreme,
                int inward, const BoxFitOptions& options) {
  constexpr double kBin = 0.01;
  const int bins = std::max(1, static_cast<int>(std::ceil(options.wall_search_m / kBin)));
  std::vector<double> histogram(static_cast<size_t>(bins), 0.0);
  for (size_t i = 0; i < w.size(); ++i) {
    const int b = static_cast<int>(std::floor(inward * (w[i] - extreme) / kBin + 0.5));
    if (b >= 0 && b < bins) histogram[static_cast<size_t>(b)] += weight[i];
  }
  std::vector<double> smooth(histogram.size(), 0.0);
  for (int b = 0; b < bins; ++b)
    for (int k = std::max(0, b - 2); k <= std::min(bins - 1, b + 2); ++k)
      smooth[static_cast<size_t>(b)] += histogram[static_cast<size_t>(k)];
  const double peak = *std::max_element(smooth.begin(), smooth.end());
  int first = 0;
  while (first + 1 < bins && smooth[static_cast<size_t>(first)] < 0.5 * peak) ++first;
  const double start = extreme + inward * first * kBin;
  std::vector<double> near, near_weight;
  for (size_t i = 0; i < w.size(); ++i) {
    if (std::abs(w[i] - start) > options.wall_band_m) continue;
    near.push_back(w[i]);
    near_weight.push_back(weight[i]);
  }
  return near.empty() ? start : Quantile(near, near_weight, 0.5);
}

// Steps 3-4: the yaw, the sides and the height of the box points.
void FitRectangle(const BoxPoints& points, const Eigen::Vector3d& plane, const BoxPrior& prior,
                  const BoxFitOptions& options, BoxFit& fit) {
  const double yaw = SearchYaw(points, options);
  const Eigen::Vector4d e = TrimmedExtents(points, yaw, options.trim_fraction);
  std::vector<double> u, v;
  Project(points.xy, yaw, &u, &v);
  const auto& wt = points.weight;
  const Eigen::Vector2d su(FaceNear(u, wt, e[0], +1, options), FaceNear(u, wt, e[1], -1, options));
  const Eigen::Vector2d sv(FaceNear(v, wt, e[2], +1, options), FaceNear(v, wt, e[3], -1, options));
  const Eigen::Vector2d centre_uv((su[0] + su[1]) / 2, (sv[0] + sv[1]) / 2);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d centre_xy(c * centre_uv.x() - s * centre_uv.y(),
                                  s * centre_uv.x() + c * centre_uv.y());
  // The top likewise from the trimmed maximum height, above the ground under
  // the centre (a box on a slope stands on that point).
  fit.ground_height_m = plane.dot(Eigen::Vector3d(centre_xy.x(), centre_xy.y(), 1));
  const double z_max = Quantile(points.z, wt, 1 - options.trim_fraction);
  const double top = FaceNear(points.z, wt, z_max, -1, options) - fit.ground_height_m;
  fit.box.yaw_rad = yaw;
  fit.box.size_m = {su[1] - su[0], sv[1] - sv[0], top};
  fit.box.centre_in_world << centre_xy + prior.centre_xy_in_world, fit.ground_height_m + top / 2;
}

}  // namespace

StatusOr<std::vector<ElevationComparison>> CompareElevation(
    std::span<const ElevationGrid* const> estimates, const ElevationGrid& truth,
    const BoolGrid* mask) {
  CMAP_RETURN_IF_ERROR(CheckInputs(estimates, truth, mask));
  std::vector<ElevationComparison> results(estimates.size());
  std::vector<double> sum(estimates.size()), sum_sq(estimates.size());
  int truth_cells = 0, common = 0;
  for (int ix = 0; ix < truth.size_x(); ++ix) {
    for (int iy = 0; iy < truth.size_y(); ++iy) {
      if (!truth.observed(ix, iy) || (mask && !(*mask)(ix, iy))) continue;
      ++truth_cells;
      const Eigen::Vector2d centre = truth.CellCentre(ix, iy);
      std::vector<double> heights;
      for (size_t e = 0; e < estimates.size(); ++e) {
        if (const auto h = estimates[e]->HeightAt(centre)) {
          heights.push_back(*h);
          ++results[e].truth_cells;  // observed by this estimate, for its coverage
        }
      }
      if (heights.size() != estimates.size()) continue;
      ++common;
      for (size_t e = 0; e < estimates.size(); ++e) {
        const double error = heights[e] - truth.height_m(ix, iy);
        sum[e] += error;
        sum_sq[e] += error * error;
        results[e].max_abs_error_m = std::max(results[e].max_abs_error_m, std::abs(error));
      }
    }
  }
  if (truth_cells == 0) return FailedPrecondition("the truth has no observed cell (in the mask)");
  if (common == 0)
    return FailedPrecondition(
        fmt::format("no truth cell is observed by all {} estimates", estimates.size()));
  for (size_t e = 0; e < estimates.size(); ++e) {
    ElevationComparison& r = results[e];
    r.coverage = static_cast<double>(r.truth_cells) / truth_cells;
    r.truth_cells = truth_cells;
    r.cells_compared = common;
    r.common_coverage = static_cast<double>(common) / truth_cells;
    r.rmse_m = std::sqrt(sum_sq[e] / common);
    r.mean_error_m = sum[e] / common;
  }
  return results;
}

StatusOr<ElevationComparison> CompareElevation(const ElevationGrid& estimate,
                                               const ElevationGrid& truth, const BoolGrid* mask) {
  const ElevationGrid* one[] = {&estimate};
  auto results = CompareElevation(one, truth, mask);
  if (!results.ok()) return results.status();
  return results->front();
}

std::array<Eigen::Vector3d, 8> Box::Corners() const {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = size_m / 2;
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  std::array<Eigen::Vector3d, 8> corners;
  for (int level = 0; level < 2; ++level)
    for (int k = 0; k < 4; ++k)
      corners[level * 4 + k] = centre_in_world + R * Eigen::Vector3d(sx[k] * h.x(), sy[k] * h.y(),
                                                                     (2 * level - 1) * h.z());
  return corners;
}

bool BoxFitOptions::IsValid(std::string* why) const {
  std::string message;
  if (!(min_height_above_ground_m > 0.0))
    message = "box.min_height_above_ground_m must be > 0";
  else if (!(ground_ring_width_m > 0.0))
    message = "box.ground_ring_width_m must be > 0";
  else if (!(trim_fraction >= 0.0 && trim_fraction < 0.25))
    message = "box.trim_fraction must be in [0, 0.25)";
  else if (!(wall_band_m >= 0.0))
    message = "box.wall_band_m must be >= 0";
  else if (!(wall_search_m > 0.0 && wall_search_m <= 5.0))
    message = "box.wall_search_m must be in (0, 5]";
  else if (!(yaw_step_rad > 0.0 && yaw_step_rad < 0.5))
    message = "box.yaw_step_rad must be in (0, 0.5)";
  else if (min_box_points < 3 || min_ground_points < 3)
    message = "box.min_box_points and box.min_ground_points must be >= 3";
  if (why) *why = message;
  return message.empty();
}

StatusOr<BoxFit> FitReferenceBox(const Eigen::Matrix3Xf& points_in_world, const BoxPrior& prior,
                                 const BoxFitOptions& options, std::span<const int> point_weights) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  if (!(prior.search_radius_m > 0.0)) return InvalidArgument("search_radius_m must be > 0");
  if (!point_weights.empty() && point_weights.size() != size_t(points_in_world.cols()))
    return InvalidArgument(fmt::format("{} point weights for {} points", point_weights.size(),
                                       points_in_world.cols()));
  const double r_in = prior.search_radius_m, r_out = r_in + options.ground_ring_width_m;
  std::vector<Eigen::Vector3d> inside, ring;  // relative to the prior centre in x-y
  std::vector<double> inside_weight;
  for (Eigen::Index i = 0; i < points_in_world.cols(); ++i) {
    Eigen::Vector3d p = points_in_world.col(i).cast<double>();
    const double weight = point_weights.empty() ? 1.0 : point_weights[size_t(i)];
    if (!p.allFinite() || !(weight > 0.0)) continue;
    p.head<2>() -= prior.centre_xy_in_world;
    const double r = p.head<2>().norm();
    if (r <= r_in)
      inside.push_back(p), inside_weight.push_back(weight);
    else if (r <= r_out)
      ring.push_back(p);
  }
  // Step 1: the ground plane z = a x + b y + c.
  BoxFit fit;
  Eigen::Vector3d plane(0, 0, prior.ground_height_m.value_or(0.0));
  if (!prior.ground_height_m) {
    auto fitted = GroundPlane(ring, options);
    if (!fitted.ok()) return fitted.status();
    plane = *fitted;
    fit.ground_points = static_cast<int>(ring.size());
  }
  // Step 2: the points standing above it.
  BoxPoints points;
  for (size_t i = 0; i < inside.size(); ++i) {
    const Eigen::Vector3d& p = inside[i];
    const double above = p.z() - plane.dot(Eigen::Vector3d(p.x(), p.y(), 1));
    if (above < options.min_height_above_ground_m) continue;
    points.xy.push_back(p.head<2>());
    points.z.push_back(p.z());
    points.weight.push_back(inside_weight[i]);
  }
  fit.box_points = static_cast<int>(points.xy.size());
  if (fit.box_points < options.min_box_points)
    return FailedPrecondition(fmt::format(
        "{} points above the ground within {} m of ({}, {}), need {}", fit.box_points, r_in,
        prior.centre_xy_in_world.x(), prior.centre_xy_in_world.y(), options.min_box_points));
  FitRectangle(points, plane, prior, options, fit);
  return fit;
}

BoxError CompareBoxes(const Box& estimate, const Box& truth) {
  // The estimate's description whose yaw is nearest the truth's.
  Box best = estimate;
  double best_diff = std::numeric_limits<double>::max();
  for (int k = 0; k < 4; ++k) {
    Box turned = estimate;
    turned.yaw_rad = estimate.yaw_rad + k * M_PI / 2;
    if (k % 2 == 1) std::swap(turned.size_m.x(), turned.size_m.y());
    const double diff = std::abs(std::remainder(turned.yaw_rad - truth.yaw_rad, 2 * M_PI));
    if (diff < best_diff) best_diff = diff, best = turned;
  }
  BoxError error;
  error.size_error_m = best.size_m - truth.size_m;
  error.max_abs_size_error_m = error.size_error_m.cwiseAbs().maxCoeff();
  error.yaw_error_rad = best_diff;
  error.centre_error_m = (best.centre_in_world - truth.centre_in_world).norm();
  const auto a = best.Corners(), b = truth.Corners();
  for (int i = 0; i < 8; ++i) {
    const double d = (a[i] - b[i]).norm();
    error.max_corner_error_m = std::max(error.max_corner_error_m, d);
    error.mean_corner_error_m += d / 8;
  }
  return error;
}

}  // namespace cmap::map
