// Robot trajectories: planned 2D paths (waypoints, loops, lawn-mower patterns), timed at a
// constant speed with rounded corners, and lifted onto the terrain as 6-DoF body poses.
//
// A path is a polyline in the world xy plane (metres). Corners are rounded by circular arcs
// of corner_radius_m (shrunk where segments are short); corners too sharp for an arc become
// point turns at turn_rate_deg_s, and arcs are slowed so the yaw rate never exceeds it.
// Body frame: x forward, y left, z up; its origin is body_height_m above the terrain along
// the surface normal, and roll/pitch come from the plane through the four wheel contacts.
// Everything here is a pure function of its inputs; thread-safe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose3.h"
#include "io/trajectory_io.h"
#include "simulation/scene.h"

namespace cmap::sim {

enum class PathKind { kWaypoints, kLoop, kLawnmower };

struct PathOptions {
  PathKind kind = PathKind::kWaypoints;
  double speed_mps = 0.8;
  double corner_radius_m = 3.0;
  double turn_rate_deg_s = 20.0;
  std::vector<Eigen::Vector2d> waypoints_m;  // kWaypoints: at least two
  // kLoop: a circle (approximated by loop_sides straight sides), traversed `laps` times.
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double radius_m = 30.0;
  double laps = 1.0;
  double start_angle_deg = 0.0;
  bool clockwise = false;
  int loop_sides = 36;
  // kLawnmower: `rows` parallel rows of length_m, spacing_m apart, starting at origin_m and
  // heading along heading_deg, stepping to the left.
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double length_m = 80.0;
  double spacing_m = 10.0;
  int rows = 4;
  double heading_deg = 0.0;

  bool IsValid(std::string* error) const;
};

// The polyline the options describe (before corner rounding).
std::vector<Eigen::Vector2d> PathPolyline(const PathOptions& options);

// A planar pose along the path.
struct PlanarPose {
  Eigen::Vector2d position_m;
  double yaw_rad;
};

// The polyline timed at the options' speed and turn rate, with rounded corners.
class TimedPath {
 public:
  TimedPath(const std::vector<Eigen::Vector2d>& polyline, const PathOptions& options);
  double duration_s() const { return duration_s_; }
  double length_m() const { return length_m_; }
  // The pose at time t, clamped to [0, duration_s()].
  PlanarPose At(double t_s) const;
  // Points along the path every `spacing_m`, for keeping rocks off it.
  std::vector<Eigen::Vector2d> Sample(double spacing_m) const;

 private:
  struct Piece {
    enum Kind { kLine, kArc, kTurn } kind;
    double start_s, duration_s;
    Eigen::Vector2d start_m;          // line start, arc centre, or turn position
    Eigen::Vector2d direction;        // unit direction of a line
    double speed_mps;                 // lines and arcs
    double yaw0_rad, yaw_rate_rad_s;  // heading at start and its rate
    double radius_m;  // arcs: start point = centre + radius * (sin yaw0, -cos yaw0) * sign
  };
  PlanarPose Evaluate(const Piece& p, double dt) const;
  std::vector<Piece> pieces_;
  double duration_s_ = 0.0;
  double length_m_ = 0.0;
};

// The footprint of a rover for lifting planar poses onto the terrain.
struct ChassisOptions {
  double body_height_m = 0.5;
  double wheelbase_m = 1.0;  // front-rear contact distance
  double track_m = 0.8;      // left-right contact distance
  bool IsValid(std::string* error) const;
};

// T_world_body on the terrain of `scene` for the planar pose.
Pose3 PoseOnTerrain(const Scene& scene, const PlanarPose& planar, const ChassisOptions& chassis);

// Ground-truth poses at stamps k / rate_hz for k = 0 .. floor(min(duration, path) * rate_hz).
Trajectory SampleTrajectory(const Scene& scene, const TimedPath& path,
                            const ChassisOptions& chassis, double rate_hz, double max_duration_s);

// Ground-truth poses at stamps k / rate_hz for k = first_k .. last_k (none when last_k <
// first_k). Before 0 the robot stands at the path's start, after its end at its end, as
// TimedPath::At clamps.
Trajectory SampleTrajectoryOver(const Scene& scene, const TimedPath& path,
                                const ChassisOptions& chassis, double rate_hz, int first_k,
                                int last_k);

}  // namespace cmap::sim
