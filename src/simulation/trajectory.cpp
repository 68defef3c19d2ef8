#include "simulation/trajectory.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMinArcRadius_m = 0.1;  // below this a corner is a point turn

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
double Heading(const Eigen::Vector2d& u) { return std::atan2(u.y(), u.x()); }

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

std::vector<Eigen::Vector2d> WithoutRepeats(const std::vector<Eigen::Vector2d>& in) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : in)
    if (out.empty() || (p - out.back()).norm() > 1e-6) out.push_back(p);
  return out;
}

}  // namespace

bool PathOptions::IsValid(std::string* error) const {
  if (!(speed_mps > 0.05 && speed_mps <= 5.0))
    return Fail(error, fmt::format("speed_mps {} not in (0.05, 5]", speed_mps));
  if (!(corner_radius_m >= 0) || !(turn_rate_deg_s > 0 && turn_rate_deg_s <= 180))
    return Fail(error, "corner_radius_m >= 0 and turn_rate_deg_s in (0, 180]");
  if (kind == PathKind::kWaypoints && WithoutRepeats(waypoints_m).size() < 2)
    return Fail(error, "waypoints_m needs at least two distinct points");
  if (kind == PathKind::kLoop &&
      (!(radius_m > 0.5) || !(laps > 0 && laps <= 100) || loop_sides < 3))
    return Fail(error, "loop: radius_m > 0.5, laps in (0, 100], loop_sides >= 3");
  if (kind == PathKind::kLawnmower &&
      (!(length_m > 0) || !(spacing_m > 0) || rows < 1 || rows > 1000))
    return Fail(error, "lawnmower: length_m > 0, spacing_m > 0, rows in [1, 1000]");
  return true;
}

std::vector<Eigen::Vector2d> PathPolyline(const PathOptions& o) {
  std::vector<Eigen::Vector2d> points;
  if (o.kind == PathKind::kWaypoints) return WithoutRepeats(o.waypoints_m);
  if (o.kind == PathKind::kLoop) {
    const int n = std::max(2, int(std::lround(o.laps * o.loop_sides)));
    const double sign = o.clockwise ? -1.0 : 1.0;
    for (int k = 0; k <= n; ++k) {
      const double a = o.start_angle_deg * kDegToRad + sign * 2.0 * M_PI * k / o.loop_sides;
      points.push_back(o.center_m + o.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return points;
  }
  const double h = o.heading_deg * kDegToRad;
  const Eigen::Vector2d along(std::cos(h), std::sin(h)), left(-std::sin(h), std::cos(h));
  for (int r = 0; r < o.rows; ++r) {
    const Eigen::Vector2d start = o.origin_m + r * o.spacing_m * left;
    const Eigen::Vector2d end = start + o.length_m * along;
    points.push_back(r % 2 == 0 ? start : end);
    points.push_back(r % 2 == 0 ? end : start);
  }
  return points;
}

TimedPath::TimedPath(const std::vector<Eigen::Vector2d>& polyline, const PathOptions& o) {
  const std::vector<Eigen::Vector2d> p = WithoutRepeats(polyline);
  const size_t n = p.size();
  const double v = o.speed_mps, w = o.turn_rate_deg_s * kDegToRad;
  std::vector<Eigen::Vector2d> u(n - 1);
  std::vector<double> len(n - 1), cut(n, 0.0), turn(n, 0.0);
  for (size_t k = 0; k + 1 < n; ++k) {
    len[k] = (p[k + 1] - p[k]).norm();
    u[k] = (p[k + 1] - p[k]) / len[k];
  }
  // Step 1: the corner at each interior vertex, as an arc cut back from the vertex by cut[k].
  for (size_t k = 1; k + 1 < n; ++k) {
    turn[k] = std::atan2(Cross(u[k - 1], u[k]), u[k - 1].dot(u[k]));
    const double half_tan = std::tan(0.5 * std::abs(turn[k]));
    if (half_tan < 1e-9) continue;
    cut[k] = std::min(o.corner_radius_m * half_tan, 0.5 * std::min(len[k - 1], len[k]));
    if (cut[k] / half_tan < kMinArcRadius_m) cut[k] = 0.0;  // too sharp: turn on the spot
  }
  // Step 2: lines between the cuts, then the arc or point turn at the next vertex.
  double t = 0.0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const double yaw = Heading(u[k]);
    const double line = len[k] - cut[k] - cut[k + 1];
    pieces_.push_back({Piece::kLine, t, line / v, p[k] + cut[k] * u[k], u[k], v, yaw, 0.0, 0.0});
    t += line / v;
    length_m_ += line;
    if (k + 2 > n - 1 || turn[k + 1] == 0.0) continue;
    const double s = turn[k + 1] > 0 ? 1.0 : -1.0, angle = std::abs(turn[k + 1]);
    if (cut[k + 1] > 0.0) {
      const double r = cut[k + 1] / std::tan(0.5 * angle);
      const double speed = std::min(v, w * r);  // keep the yaw rate within the turn rate
      const Eigen::Vector2d a = p[k + 1] - cut[k + 1] * u[k];
      const Eigen::Vector2d centre = a + s * r * Eigen::Vector2d(-u[k].y(), u[k].x());
      pieces_.push_back(
          {Piece::kArc, t, r * angle / speed, centre, u[k], speed, yaw, s * speed / r, r});
      t += r * angle / speed;
      length_m_ += r * angle;
    } else {
      pieces_.push_back({Piece::kTurn, t, angle / w, p[k + 1], u[k], 0.0, yaw, s * w, 0.0});
      t += angle / w;
    }
  }
  duration_s_ = t;
}

PlanarPose TimedPath::Evaluate(const Piece& p, double dt) const {
  const double yaw = p.yaw0_rad + p.yaw_rate_rad_s * dt;
  switch (p.kind) {
    case Piece::kLine:
      return {p.start_m + p.speed_mps * dt * p.direction, yaw};
    case Piece::kArc: {
      const double s = p.yaw_rate_rad_s > 0 ? 1.0 : -1.0;
      return {p.start_m + s * p.radius_m * Eigen::Vector2d(std::sin(yaw), -std::cos(yaw)), yaw};
    }
    case Piece::kTurn:
      break;
  }
  return {p.start_m, yaw};
}

PlanarPose TimedPath::At(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                             [](double x, const Piece& p) { return x < p.start_s; });
  const Piece& p = it == pieces_.begin() ? pieces_.front() : *(it - 1);
  return Evaluate(p, std::min(t - p.start_s, p.duration_s));
}

std::vector<Eigen::Vector2d> TimedPath::Sample(double spacing_m) const {
  std::vector<Eigen::Vector2d> out;
  const double dt = spacing_m / pieces_.front().speed_mps;
  for (double t = 0.0; t < duration_s_; t += dt) out.push_back(At(t).position_m);
  out.push_back(At(duration_s_).position_m);
  return out;
}

bool ChassisOptions::IsValid(std::string* error) const {
  if (!(body_height_m >= 0 && body_height_m < 5) || !(wheelbase_m > 0.1 && wheelbase_m < 10) ||
      !(track_m > 0.1 && track_m < 10))
    return Fail(error, "chassis: body_height_m in [0, 5), wheelbase_m and track_m in (0.1, 10)");
  return true;
}

Pose3 PoseOnTerrain(const Scene& scene, const PlanarPose& planar, const ChassisOptions& c) {
  const Eigen::Vector2d fwd(std::cos(planar.yaw_rad), std::sin(planar.yaw_rad));
  const Eigen::Vector2d left(-fwd.y(), fwd.x());
  auto ground = [&](double a, double b) {
    const Eigen::Vector2d q = planar.position_m + a * fwd + b * left;
    return double(scene.HeightAt(float(q.x()), float(q.y())));
  };
  const double hl = 0.5 * c.wheelbase_m, ht = 0.5 * c.track_m;
  const double fl = ground(hl, ht), fr = ground(hl, -ht), rl = ground(-hl, ht),
               rr = ground(-hl, -ht);
  // The contact plane's slopes along the heading and to the left.
  const double slope_fwd = ((fl + fr) - (rl + rr)) / (2.0 * c.wheelbase_m);
  const double slope_left = ((fl + rl) - (fr + rr)) / (2.0 * c.track_m);
  const Eigen::Vector3d f3(fwd.x(), fwd.y(), 0.0), l3(left.x(), left.y(), 0.0);
  const Eigen::Vector3d normal =
      (Eigen::Vector3d::UnitZ() - slope_fwd * f3 - slope_left * l3).normalized();
  // Body x in the contact plane with the heading's xy direction, so the pose's ZYX yaw is
  // exactly the planned heading (a plain projection onto the plane would skew it on slopes).
  const Eigen::Vector3d x =
      (f3 - f3.dot(normal) / normal.z() * Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d R;
  R << x, normal.cross(x), normal;
  const Eigen::Vector3d contact(planar.position_m.x(), planar.position_m.y(),
                                0.25 * (fl + fr + rl + rr));
  return Pose3(R, contact + c.body_height_m * normal);
}

Trajectory SampleTrajectory(const Scene& scene, const TimedPath& path,
                            const ChassisOptions& chassis, double rate_hz, double max_duration_s) {
  const double duration = std::min(path.duration_s(), max_duration_s);
  const int frames = int(std::floor(duration * rate_hz + 1e-9)) + 1;
  return SampleTrajectoryOver(scene, path, chassis, rate_hz, 0, frames - 1);
}

Trajectory SampleTrajectoryOver(const Scene& scene, const TimedPath& path,
                                const ChassisOptions& chassis, double rate_hz, int first_k,
                                int last_k) {
  Trajectory out;
  out.reserve(std::max(0, last_k - first_k + 1));
  for (int k = first_k; k <= last_k; ++k) {
    const double t = k / rate_hz;
    out.push_back({t, PoseOnTerrain(scene, path.At(t), chassis)});
  }
  return out;
}

}  // namespace cmap::sim
