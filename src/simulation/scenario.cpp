#include "simulation/scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "io/dataset_yaml.h"
#include "simulation/sensors.h"

namespace cmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Reads an optional fixed-size vector under `key` into an Eigen vector.
template <int N>
void ReadVector(YamlMapReader& r, const std::string& key, Eigen::Matrix<double, N, 1>* out) {
  std::vector<double> v;
  if (!r.Has(key)) return (void)r.Child(key, false);
  r.Optional(key, &v);
  if (v.size() != size_t(N)) return r.Fail(key, fmt::format("needs {} numbers", N));
  for (int k = 0; k < N; ++k) (*out)[k] = v[k];
}

// A child map read by `fn(reader) -> Status` when present; its unknown keys are errors too.
template <typename Fn>
Status ReadSection(YamlMapReader& parent, const std::string& key, bool required, Fn fn) {
  const YAML::Node node = parent.Child(key, required);
  if (!node.IsDefined()) return parent.status();
  const std::string context = parent.context().empty() ? key : parent.context() + "." + key;
  YamlMapReader r(node, context, parent.file());
  CMAP_RETURN_IF_ERROR(fn(r));
  return r.Finish();
}

Status ReadWorld(YamlMapReader& root, WorldOptions* w) {
  return ReadSection(root, "world", false, [&](YamlMapReader& r) {
    r.Optional("size_m", &w->size_m).Optional("resolution_m", &w->resolution_m);
    r.Optional("regolith_albedo", &w->regolith_albedo)
        .Optional("sun_azimuth_deg", &w->sun_azimuth_deg);
    r.Optional("sun_elevation_deg", &w->sun_elevation_deg);
    CMAP_RETURN_IF_ERROR(ReadSection(r, "terrain", false, [&](YamlMapReader& t) {
      t.Optional("hill_amplitude_m", &w->terrain.hill_amplitude_m)
          .Optional("hill_wavelength_m", &w->terrain.hill_wavelength_m);
      t.Optional("octaves", &w->terrain.octaves).Optional("persistence", &w->terrain.persistence);
      return Status::Ok();
    }));
    CMAP_RETURN_IF_ERROR(ReadSection(r, "craters", false, [&](YamlMapReader& c) {
      c.Optional("per_km2", &w->craters.per_km2).Optional("min_radius_m", &w->craters.min_radius_m);
      c.Optional("max_radius_m", &w->craters.max_radius_m)
          .Optional("size_exponent", &w->craters.size_exponent);
      c.Optional("depth_to_diameter", &w->craters.depth_to_diameter);
      return Status::Ok();
    }));
    CMAP_RETURN_IF_ERROR(ReadSection(r, "rocks", false, [&](YamlMapReader& k) {
      k.Optional("per_100m2", &w->rocks.per_100m2)
          .Optional("min_diameter_m", &w->rocks.min_diameter_m);
      k.Optional("max_diameter_m", &w->rocks.max_diameter_m)
          .Optional("size_exponent", &w->rocks.size_exponent);
      k.Optional("drive_over_diameter_m", &w->rocks.drive_over_diameter_m);
      return Status::Ok();
    }));
    CMAP_RETURN_IF_ERROR(ReadSection(r, "reference_box", false, [&](YamlMapReader& b) {
      b.Optional("enabled", &w->reference_box.enabled)
          .Optional("yaw_deg", &w->reference_box.yaw_deg);
      ReadVector(b, "center_m", &w->reference_box.center_m);
      ReadVector(b, "size_m", &w->reference_box.size_m);
      return Status::Ok();
    }));
    return ReadSection(r, "skylight", false, [&](YamlMapReader& k) {
      w->skylight.enabled = true;  // present means wanted, unless it says enabled: false
      k.Optional("enabled", &w->skylight.enabled).Optional("radius_m", &w->skylight.radius_m);
      k.Optional("depth_m", &w->skylight.depth_m);
      ReadVector(k, "center_m", &w->skylight.center_m);
      return Status::Ok();
    });
  });
}

Status ReadMount(YamlMapReader& sensor, Pose3* T_body_sensor, SensorKind kind) {
  Eigen::Vector3d t(0, 0, 1), rpy(0, 0, 0);
  CMAP_RETURN_IF_ERROR(ReadSection(sensor, "mount", false, [&](YamlMapReader& m) {
    ReadVector(m, "translation_m", &t);
    ReadVector(m, "rpy_deg", &rpy);
    return Status::Ok();
  }));
  Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy.z() * kDegToRad, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(rpy.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(rpy.x() * kDegToRad, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
  if (kind == SensorKind::kStereo) R = R * LinkToOpticalRotation();
  *T_body_sensor = Pose3(Eigen::Quaterniond(R).normalized(), t);
  return Status::Ok();
}

Status ReadSensor(YamlMapReader& robot, SensorCalib* s) {
  return ReadSection(robot, "sensor", true, [&](YamlMapReader& r) {
    std::string kind = "lidar";
    r.Required("kind", &kind).Optional("rate_hz", &s->rate_hz);
    auto parsed = ParseSensorKind(kind);
    if (!parsed.ok()) {
      r.Fail("kind", parsed.status().message());
      r.Child("lidar", false), r.Child("stereo", false);  // report the kind, not these keys
      return Status::Ok();
    }
    s->kind = *parsed;
    CMAP_RETURN_IF_ERROR(ReadMount(r, &s->T_body_sensor, s->kind));
    // Only the intrinsics block of the chosen kind is read: the other one is an unknown key.
    if (s->kind == SensorKind::kLidar)
      return ReadSection(r, "lidar", false, [&](YamlMapReader& l) {
        auto& x = s->lidar;
        l.Optional("num_beams", &x.num_beams).Optional("vertical_min_deg", &x.vertical_min_deg);
        l.Optional("vertical_max_deg", &x.vertical_max_deg).Optional("columns", &x.columns);
        l.Optional("min_range_m", &x.min_range_m).Optional("max_range_m", &x.max_range_m);
        l.Optional("range_noise_stddev_m", &x.range_noise_stddev_m);
        return Status::Ok();
      });
    return ReadSection(r, "stereo", false, [&](YamlMapReader& c) {
      auto& x = s->stereo;
      c.Optional("width_px", &x.width_px).Optional("height_px", &x.height_px);
      c.Optional("fx_px", &x.fx_px).Optional("fy_px", &x.fy_px).Optional("cx_px", &x.cx_px);
      c.Optional("cy_px", &x.cy_px).Optional("baseline_m", &x.baseline_m);
      c.Optional("min_range_m", &x.min_range_m).Optional("max_range_m", &x.max_range_m);
      c.Optional("depth_noise_coeff_per_m", &x.depth_noise_coeff_per_m);
      return Status::Ok();
    });
  });
}

Status ReadTrajectory(YamlMapReader& robot, PathOptions* p) {
  return ReadSection(robot, "trajectory", true, [&](YamlMapReader& r) {
    std::string type;
    r.Required("type", &type).Optional("speed_mps", &p->speed_mps);
    r.Optional("corner_radius_m", &p->corner_radius_m)
        .Optional("turn_rate_deg_s", &p->turn_rate_deg_s);
    if (type == "waypoints") {
      p->kind = PathKind::kWaypoints;
      std::vector<std::vector<double>> points;
      r.Required("waypoints_m", &points);
      for (const auto& q : points) {
        if (q.size() != 2) {
          r.Fail("waypoints_m", "entries must be [x, y]");
          break;
        }
        p->waypoints_m.emplace_back(q[0], q[1]);
      }
    } else if (type == "loop") {
      p->kind = PathKind::kLoop;
      ReadVector(r, "center_m", &p->center_m);
      r.Required("radius_m", &p->radius_m)
          .Optional("laps", &p->laps)
          .Optional("clockwise", &p->clockwise);
      r.Optional("start_angle_deg", &p->start_angle_deg).Optional("sides", &p->loop_sides);
    } else if (type == "lawnmower") {
      p->kind = PathKind::kLawnmower;
      ReadVector(r, "origin_m", &p->origin_m);
      r.Required("length_m", &p->length_m)
          .Required("spacing_m", &p->spacing_m)
          .Required("rows", &p->rows);
      r.Optional("heading_deg", &p->heading_deg);
    } else {
      r.Fail("type", fmt::format("'{}' is not waypoints, loop or lawnmower", type));
      // Report the type, not the keys that belong to the intended one.
      for (const char* key :
           {"waypoints_m", "center_m", "radius_m", "laps", "clockwise", "start_angle_deg", "sides",
            "origin_m", "length_m", "spacing_m", "rows", "heading_deg"})
        r.Child(key, false);
    }
    return Status::Ok();
  });
}

StatusOr<RobotOptions> ReadRobot(const YAML::Node& node, const std::string& context,
                                 const std::string& file) {
  RobotOptions robot;
  YamlMapReader r(node, context, file);
  r.Required("name", &robot.name).Required("id", &robot.id).Optional("platform", &robot.platform);
  CMAP_RETURN_IF_ERROR(ReadSection(r, "chassis", false, [&](YamlMapReader& c) {
    c.Optional("body_height_m", &robot.chassis.body_height_m)
        .Optional("wheelbase_m", &robot.chassis.wheelbase_m);
    c.Optional("track_m", &robot.chassis.track_m);
    return Status::Ok();
  }));
  CMAP_RETURN_IF_ERROR(ReadSensor(r, &robot.sensor));
  CMAP_RETURN_IF_ERROR(ReadTrajectory(r, &robot.trajectory));
  CMAP_RETURN_IF_ERROR(ReadSection(r, "odometry", false, [&](YamlMapReader& o) {
    auto& n = robot.odometry;
    o.Optional("scale_error", &n.scale_error).Optional("yaw_bias_rad_per_m", &n.yaw_bias_rad_per_m);
    o.Optional("yaw_noise_rad_per_sqrt_m", &n.yaw_noise_rad_per_sqrt_m);
    o.Optional("translation_noise_m_per_sqrt_m", &n.translation_noise_m_per_sqrt_m);
    o.Optional("tilt_noise_rad", &n.tilt_noise_rad);
    return Status::Ok();
  }));
  CMAP_RETURN_IF_ERROR(ReadSection(r, "detector", false, [&](YamlMapReader& d) {
    auto& x = robot.detector;
    d.Optional("enabled", &x.enabled)
        .Optional("rate_hz", &x.rate_hz)
        .Optional("max_range_m", &x.max_range_m);
    d.Optional("horizontal_fov_deg", &x.horizontal_fov_deg)
        .Optional("vertical_fov_deg", &x.vertical_fov_deg);
    d.Optional("target_height_m", &x.target_height_m)
        .Optional("translation_noise_m", &x.translation_noise_m);
    d.Optional("translation_noise_per_m", &x.translation_noise_per_m);
    d.Optional("rotation_noise_rad", &x.rotation_noise_rad);
    return Status::Ok();
  }));
  CMAP_RETURN_IF_ERROR(r.Finish());
  robot.sensor.frame =
      robot.name + (robot.sensor.kind == SensorKind::kStereo ? "/camera" : "/lidar");
  return robot;
}

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// A map from robot name to seconds under `key` (which names are robots is checked by
// Scenario::IsValid, once the robots are read).
void ReadPerRobotSeconds(YamlMapReader& r, const std::string& key, std::map<std::string, double>* out) {
  const YAML::Node node = r.Child(key, false);
  if (!node.IsDefined() || !r.status().ok()) return;
  if (!node.IsMap()) return r.Fail(key, "must map robot names to seconds, e.g. {reu2: 7.5}");
  for (const auto& entry : node) {
    try {
      (*out)[entry.first.as<std::string>()] = entry.second.as<double>();
    } catch (const YAML::Exception&) {
      return r.Fail(key, fmt::format("'{}' must be a number of seconds", entry.first.as<std::string>("?")));
    }
  }
}

// The optional `recording` section; empty (`recording:`) is the idealised recording too.
Status ReadRecording(YamlMapReader& root, RecordingOptions* rec) {
  if (root.Has("recording") && root.Child("recording", false).IsNull()) return Status::Ok();
  return ReadSection(root, "recording", false, [&](YamlMapReader& r) {
    r.Optional("odometry_rate_hz", &rec->odometry_rate_hz)
        .Optional("scan_stamp_jitter_s", &rec->scan_stamp_jitter_s);
    r.Optional("start_epoch_s", &rec->start_epoch_s).Optional("groundtruth", &rec->groundtruth);
    ReadPerRobotSeconds(r, "robot_start_s", &rec->robot_start_s);
    ReadPerRobotSeconds(r, "clock_offsets_s", &rec->clock_offsets_s);
    return Status::Ok();
  });
}

// The recording's ranges, that it names only robots, and that the jitter keeps every
// robot's scan stamps increasing.
bool RecordingFitsRobots(const RecordingOptions& rec, const std::vector<RobotOptions>& robots,
                         std::string* error) {
  if (!rec.IsValid(error)) return false;
  auto is_robot = [&](const std::string& name) {
    return std::any_of(robots.begin(), robots.end(), [&](const RobotOptions& r) { return r.name == name; });
  };
  for (const auto* per_robot : {&rec.robot_start_s, &rec.clock_offsets_s})
    for (const auto& [name, value] : *per_robot)
      if (!is_robot(name))
        return Fail(error, fmt::format("recording.{}: '{}' is not a robot",
                                       per_robot == &rec.robot_start_s ? "robot_start_s" : "clock_offsets_s",
                                       name));
  for (const RobotOptions& r : robots)
    if (!(rec.scan_stamp_jitter_s < 0.5 / r.sensor.rate_hz))
      return Fail(error, fmt::format("recording.scan_stamp_jitter_s must be under half robot '{}''s scan "
                                     "period ({} s), or its stamps could go backwards",
                                     r.name, 0.5 / r.sensor.rate_hz));
  return true;
}

// The path must stay inside the world and clear of the skylight and the reference box.
bool PathFitsWorld(const RobotOptions& r, const WorldOptions& w, std::string* error) {
  const double limit = 0.5 * w.size_m - 5.0;
  for (const auto& p : TimedPath(PathPolyline(r.trajectory), r.trajectory).Sample(0.5)) {
    if (std::abs(p.x()) > limit || std::abs(p.y()) > limit)
      return Fail(error, fmt::format("robot '{}': trajectory leaves the world ({:.1f}, {:.1f})",
                                     r.name, p.x(), p.y()));
    if (w.skylight.enabled && (p - w.skylight.center_m).norm() < w.skylight.radius_m + 2.0)
      return Fail(error,
                  fmt::format("robot '{}': trajectory drives into the skylight at ({:.1f}, {:.1f})",
                              r.name, p.x(), p.y()));
    const double box_radius =
        0.5 * w.reference_box.size_m.head<2>().norm() + 0.5 * r.chassis.track_m;
    if (w.reference_box.enabled && (p - w.reference_box.center_m).norm() < box_radius)
      return Fail(
          error,
          fmt::format("robot '{}': trajectory drives through the reference box at ({:.1f}, {:.1f})",
                      r.name, p.x(), p.y()));
  }
  return true;
}

bool RobotIsValid(const RobotOptions& r, const WorldOptions& w, std::string* error) {
  std::string e;
  const bool ok = r.chassis.IsValid(&e) && r.trajectory.IsValid(&e) && r.odometry.IsValid(&e) &&
                  r.detector.IsValid(&e) &&
                  (r.sensor.kind == SensorKind::kLidar ? IsValid(r.sensor.lidar, &e)
                                                       : IsValid(r.sensor.stereo, &e));
  if (!ok) return Fail(error, fmt::format("robot '{}': {}", r.name, e));
  if (!(r.sensor.rate_hz > 0 && r.sensor.rate_hz <= 100))
    return Fail(error, fmt::format("robot '{}': sensor.rate_hz must be in (0, 100]", r.name));
  return PathFitsWorld(r, w, error);
}

}  // namespace

Eigen::Matrix3d LinkToOpticalRotation() {
  Eigen::Matrix3d R;  // columns: optical x (right) = -y, optical y (down) = -z, optical z = x
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

bool Scenario::IsValid(std::string* error) const {
  if (!world.IsValid(error)) return false;
  if (robots.empty()) return Fail(error, "robots: at least one robot is needed");
  if (!(duration_s > 0 && duration_s <= 7200))
    return Fail(error, "duration_s must be in (0, 7200]");
  for (size_t i = 0; i < robots.size(); ++i) {
    const auto& r = robots[i];
    if (r.name.empty() || r.name.find_first_of("/ \t") != std::string::npos || r.id < 0)
      return Fail(error, fmt::format("robots[{}]: name must be a plain word and id >= 0", i));
    for (size_t j = 0; j < i; ++j)
      if (robots[j].name == r.name || robots[j].id == r.id)
        return Fail(error, fmt::format("robots[{}] repeats the name or id of robots[{}]", i, j));
    if (!RobotIsValid(r, world, error)) return false;
  }
  if (outliers.false_detections < 0 || outliers.false_detections > 100000)
    return Fail(error, "outliers.false_detections must be in [0, 100000]");
  if (outliers.false_team_matches < 0 || outliers.false_team_matches > 100000)
    return Fail(error, "outliers.false_team_matches must be in [0, 100000]");
  for (const auto& peer : team.peers)
    if (std::none_of(robots.begin(), robots.end(),
                     [&](const RobotOptions& r) { return r.name == peer; }))
      return Fail(error, fmt::format("team.peers: '{}' is not a robot", peer));
  return RecordingFitsRobots(recording, robots, error);
}

StatusOr<Scenario> LoadScenario(const std::string& path) {
  auto root = LoadYamlFile(path);
  if (!root.ok()) return root.status();
  Scenario s;
  s.source_path = path;
  YamlMapReader r(*root, "", path);
  r.Required("name", &s.name).Optional("seed", &s.seed).Optional("duration_s", &s.duration_s);
  CMAP_RETURN_IF_ERROR(ReadWorld(r, &s.world));
  const YAML::Node robots = r.Child("robots", true);
  CMAP_RETURN_IF_ERROR(ReadSection(r, "team", false, [&](YamlMapReader& t) {
    t.Optional("name", &s.team.name).Optional("peers", &s.team.peers);
    return Status::Ok();
  }));
  CMAP_RETURN_IF_ERROR(ReadSection(r, "outliers", false, [&](YamlMapReader& o) {
    o.Optional("false_detections", &s.outliers.false_detections)
        .Optional("false_team_matches", &s.outliers.false_team_matches);
    return Status::Ok();
  }));
  CMAP_RETURN_IF_ERROR(ReadRecording(r, &s.recording));
  // `swarm` configures cmap swarm's run of the recording (peers/swarm/scenario.h).
  (void)r.Child("swarm", false);
  CMAP_RETURN_IF_ERROR(r.Finish());
  if (!robots.IsSequence()) return InvalidArgument(fmt::format("{}: robots must be a list", path));
  for (size_t i = 0; i < robots.size(); ++i) {
    auto robot = ReadRobot(robots[i], fmt::format("robots[{}]", i), path);
    if (!robot.ok()) return robot.status();
    s.robots.push_back(std::move(*robot));
  }
  std::string error;
  if (!s.IsValid(&error)) return InvalidArgument(fmt::format("{}: {}", path, error));
  return s;
}

}  // namespace cmap::sim
