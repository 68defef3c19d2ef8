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

double Quantile(std::vector<double> values, double q) {
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(q * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

// The trimmed extents of xy (relative to the prior centre) turned by -yaw.
Eigen::Vector4d TrimmedExtents(const std::vector<Eigen::Vector2d>& xy, double yaw, double trim) {
  std::vector<double> u(xy.size()), v(xy.size());
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (size_t i = 0; i < xy.size(); ++i) {
    u[i] = c * xy[i].x() + s * xy[i].y();
    v[i] = -s * xy[i].x() + c * xy[i].y();
  }
  return {Quantile(u, trim), Quantile(u, 1 - trim), Quantile(v, trim), Quantile(v, 1 - trim)};
}

double TrimmedArea(const std::vector<Eigen::Vector2d>& xy, double yaw, double trim) {
  const Eigen::Vector4d e = TrimmedExtents(xy, yaw, trim);
  return (e[1] - e[0]) * (e[3] - e[2]);
}

// Step 3: the yaw in [0, pi/2) of the smallest trimmed rectangle.
double SearchYaw(const std::vector<Eigen::Vector2d>& xy, const BoxFitOptions& options) {
  double best = 0.0, best_area = std::numeric_limits<double>::max();
  const auto consider = [&](double yaw) {
    const double area = TrimmedArea(xy, yaw, options.trim_fraction);
    if (area < best_area) best_area = area, best = yaw;
  };
  for (double yaw = 0.0; yaw < M_PI / 2; yaw += options.yaw_step_rad) consider(yaw);
  const double coarse = best;
  for (int k = -10; k <= 10; ++k) consider(coarse + k * options.yaw_step_rad / 10);
  return std::fmod(best + M_PI / 2, M_PI / 2);
}

// Step 4: a side (or the top) at the median of the coordinates within `band`
// of its trimmed extreme: robust to noise, where the extreme itself is not.
double SideNear(const std::vector<double>& w, double extreme, double band) {
  std::vector<double> near;
  for (double x : w)
    if (std::abs(x - extreme) <= band) near.push_back(x);
  return near.empty() ? extreme : Median(std::move(near));
}

// Steps 3-4: the yaw, the sides and the height of the box points (xy
// relative to the prior centre, z their world heights).
void FitRectangle(const std::vector<Eigen::Vector2d>& xy, const std::vector<double>& z,
                  const Eigen::Vector3d& plane, const BoxPrior& prior, const BoxFitOptions& options,
                  BoxFit& fit) {
  const double yaw = SearchYaw(xy, options);
  const Eigen::Vector4d e = TrimmedExtents(xy, yaw, options.trim_fraction);
  std::vector<double> u(xy.size()), v(xy.size());
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (size_t i = 0; i < xy.size(); ++i) {
    u[i] = c * xy[i].x() + s * xy[i].y();
    v[i] = -s * xy[i].x() + c * xy[i].y();
  }
  const double band = options.wall_band_m;
  const Eigen::Vector2d su(SideNear(u, e[0], band), SideNear(u, e[1], band));
  const Eigen::Vector2d sv(SideNear(v, e[2], band), SideNear(v, e[3], band));
  const Eigen::Vector2d centre_uv((su[0] + su[1]) / 2, (sv[0] + sv[1]) / 2);
  const Eigen::Vector2d centre_xy(c * centre_uv.x() - s * centre_uv.y(),
                                  s * centre_uv.x() + c * centre_uv.y());
  // The top at the median of the heights near their trimmed maximum, above
  // the ground under the centre (a box on a slope stands on that point).
  fit.ground_height_m = plane.dot(Eigen::Vector3d(centre_xy.x(), centre_xy.y(), 1));
  const double top_z = SideNear(z, Quantile(z, 1 - options.trim_fraction), band);
  const double top = top_z - fit.ground_height_m;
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
  else if (!(yaw_step_rad > 0.0 && yaw_step_rad < 0.5))
    message = "box.yaw_step_rad must be in (0, 0.5)";
  else if (min_box_points < 3 || min_ground_points < 3)
    message = "box.min_box_points and box.min_ground_points must be >= 3";
  if (why) *why = message;
  return message.empty();
}

StatusOr<BoxFit> FitReferenceBox(const Eigen::Matrix3Xf& points_in_world, const BoxPrior& prior,
                                 const BoxFitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  if (!(prior.search_radius_m > 0.0)) return InvalidArgument("search_radius_m must be > 0");
  const double r_in = prior.search_radius_m, r_out = r_in + options.ground_ring_width_m;
  std::vector<Eigen::Vector3d> inside, ring;  // relative to the prior centre in x-y
  for (Eigen::Index i = 0; i < points_in_world.cols(); ++i) {
    Eigen::Vector3d p = points_in_world.col(i).cast<double>();
    if (!p.allFinite()) continue;
    p.head<2>() -= prior.centre_xy_in_world;
    const double r = p.head<2>().norm();
    if (r <= r_in)
      inside.push_back(p);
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
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> z;
  for (const auto& p : inside) {
    const double above = p.z() - plane.dot(Eigen::Vector3d(p.x(), p.y(), 1));
    if (above < options.min_height_above_ground_m) continue;
    xy.push_back(p.head<2>());
    z.push_back(p.z());
  }
  fit.box_points = static_cast<int>(xy.size());
  if (fit.box_points < options.min_box_points)
    return FailedPrecondition(fmt::format(
        "{} points above the ground within {} m of ({}, {}), need {}", fit.box_points, r_in,
        prior.centre_xy_in_world.x(), prior.centre_xy_in_world.y(), options.min_box_points));
  FitRectangle(xy, z, plane, prior, options, fit);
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
