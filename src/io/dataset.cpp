// dataset.yaml, calib.yaml and detections.csv of the dataset format; scans are in
// dataset_pcd.cpp. docs/DATASET.md is the specification these functions implement.
#include "io/dataset.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "graph/covariance.h"
#include "graph/key.h"
#include "io/dataset_yaml.h"

namespace fs = std::filesystem;

namespace cmap {
namespace {

// ---- writing ----------------------------------------------------------------------------

void EmitLidar(YAML::Emitter& out, const LidarIntrinsics& l) {
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "num_beams" << YAML::Value << l.num_beams;
  out << YAML::Key << "vertical_min_deg" << YAML::Value << l.vertical_min_deg;
  out << YAML::Key << "vertical_max_deg" << YAML::Value << l.vertical_max_deg;
  out << YAML::Key << "columns" << YAML::Value << l.columns;
  out << YAML::Key << "min_range_m" << YAML::Value << l.min_range_m;
  out << YAML::Key << "max_range_m" << YAML::Value << l.max_range_m;
  out << YAML::Key << "range_noise_stddev_m" << YAML::Value << l.range_noise_stddev_m;
  out << YAML::EndMap;
}

void EmitStereo(YAML::Emitter& out, const StereoIntrinsics& s) {
  out << YAML::Key << "stereo" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width_px" << YAML::Value << s.width_px;
  out << YAML::Key << "height_px" << YAML::Value << s.height_px;
  out << YAML::Key << "fx_px" << YAML::Value << s.fx_px;
  out << YAML::Key << "fy_px" << YAML::Value << s.fy_px;
  out << YAML::Key << "cx_px" << YAML::Value << s.cx_px;
  out << YAML::Key << "cy_px" << YAML::Value << s.cy_px;
  out << YAML::Key << "baseline_m" << YAML::Value << s.baseline_m;
  out << YAML::Key << "min_range_m" << YAML::Value << s.min_range_m;
  out << YAML::Key << "max_range_m" << YAML::Value << s.max_range_m;
  out << YAML::Key << "depth_noise_coeff_per_m" << YAML::Value << s.depth_noise_coeff_per_m;
  out << YAML::EndMap;
}

std::string CalibYaml(const RobotDataset& robot) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "robot" << YAML::Value << robot.name;
  out << YAML::Key << "body_frame" << YAML::Value << robot.body_frame;
  out << YAML::Key << "sensor_frame" << YAML::Value << robot.sensor.frame;
  out << YAML::Key << "T_body_sensor" << YAML::Value;
  EmitPose(out, robot.sensor.T_body_sensor);
  if (robot.sensor.kind == SensorKind::kLidar) EmitLidar(out, robot.sensor.lidar);
  if (robot.sensor.kind == SensorKind::kStereo) EmitStereo(out, robot.sensor.stereo);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void EmitRobotEntry(YAML::Emitter& out, const RobotDataset& r) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << r.name;
  out << YAML::Key << "id" << YAML::Value << r.id;
  out << YAML::Key << "platform" << YAML::Value << r.platform;
  out << YAML::Key << "num_scans" << YAML::Value << r.scan_paths.size();
  out << YAML::Key << "odom_frame" << YAML::Value << r.odom_frame;
  out << YAML::Key << "body_frame" << YAML::Value << r.body_frame;
  out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << SensorKindName(r.sensor.kind);
  out << YAML::Key << "frame" << YAML::Value << r.sensor.frame;
  out << YAML::Key << "rate_hz" << YAML::Value << r.sensor.rate_hz;
  out << YAML::Key << "point_type" << YAML::Value
      << (r.sensor.kind == SensorKind::kStereo ? "xyzrgb" : "xyz");
  out << YAML::EndMap;
  if (r.has_groundtruth()) out << YAML::Key << "groundtruth" << YAML::Value << "groundtruth.tum";
  if (r.T_world_odom) {
    out << YAML::Key << "T_world_odom" << YAML::Value;
    EmitPose(out, *r.T_world_odom);
  }
  out << YAML::EndMap;
}

std::string DatasetYaml(const Dataset& d) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << kDatasetFormatVersion;
  out << YAML::Key << "name" << YAML::Value << d.name;
  out << YAML::Key << "scenario" << YAML::Value << d.scenario;
  out << YAML::Key << "seed" << YAML::Value << d.seed;
  out << YAML::Key << "world_frame" << YAML::Value << d.world_frame;
  if (d.reference_box) {
    const ReferenceBox& b = *d.reference_box;
    out << YAML::Key << "reference_box" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "center_m" << YAML::Value << YAML::Flow
        << std::vector<double>{b.center_m.x(), b.center_m.y(), b.center_m.z()};
    out << YAML::Key << "size_m" << YAML::Value << YAML::Flow
        << std::vector<double>{b.size_m.x(), b.size_m.y(), b.size_m.z()};
    out << YAML::Key << "yaw_deg" << YAML::Value << b.yaw_rad * 180.0 / M_PI << YAML::EndMap;
  }
  if (!d.groundtruth_elevation.empty()) {
    out << YAML::Key << "groundtruth_elevation" << YAML::Value << d.groundtruth_elevation;
  }
  out << YAML::Key << "robots" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : d.robots) EmitRobotEntry(out, r);
  out << YAML::EndSeq << YAML::EndMap;
  return "# CMAP dataset, format described in docs/DATASET.md\n" + std::string(out.c_str()) + "\n";
}

constexpr const char* kDetectionsHeader = "stamp_s,target,tx,ty,tz,qx,qy,qz,qw";

std::string DetectionsCsv(const std::vector<RobotDetection>& detections) {
  std::string out = kDetectionsHeader;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) out += fmt::format(",cov_{}{}", r, c);
  out += "\n";
  for (const auto& d : detections) {
    const auto& t = d.T_observer_target.translation;
    const auto& q = d.T_observer_target.rotation;
    out += fmt::format("{:.6f},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", d.stamp_s,
                       d.target, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    for (int r = 0; r < 6; ++r)
      for (int c = r; c < 6; ++c) out += fmt::format(",{:.9g}", d.covariance(r, c));
    out += "\n";
  }
  return out;
}

// ---- stamps -----------------------------------------------------------------------------

std::vector<double> Stamps(const Trajectory& t) {
  std::vector<double> out;
  out.reserve(t.size());
  for (const StampedPose& p : t) out.push_back(p.stamp_s);
  return out;
}

// OK when every stamp is finite and later than the one before it; else names the first that is not.
Status CheckIncreasing(const std::vector<double>& stamps, const std::string& what) {
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (!std::isfinite(stamps[i]) || (i > 0 && !(stamps[i] > stamps[i - 1]))) {
      return InvalidArgument(fmt::format("{}: stamp {} ({:.9f}) is not finite or not after the one before it",
                                         what, i, stamps[i]));
    }
  }
  return Status::Ok();
}

std::string StampLines(const std::vector<double>& stamps) {
  std::string out;
  for (double t : stamps) out += fmt::format("{:.9f}\n", t);
  return out;
}

StatusOr<std::vector<double>> ReadStampLines(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::vector<double> stamps;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::size_t used = 0;
    double t = 0.0;
    try {
      t = std::stod(line, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || line.find_first_not_of(" \t\r", used) != std::string::npos) {
      return InvalidArgument(fmt::format("{}:{}: '{}' is not a stamp in seconds", path, number, line));
    }
    stamps.push_back(t);
  }
  CMAP_RETURN_IF_ERROR(CheckIncreasing(stamps, path));
  return stamps;
}

// ---- reading ----------------------------------------------------------------------------

Status ReadLidar(YamlMapReader& parent, LidarIntrinsics* l) {
  YamlMapReader r(parent.Child("lidar", true), parent.context() + ".lidar", parent.file());
  r.Required("num_beams", &l->num_beams).Required("vertical_min_deg", &l->vertical_min_deg);
  r.Required("vertical_max_deg", &l->vertical_max_deg).Required("columns", &l->columns);
  r.Required("min_range_m", &l->min_range_m).Required("max_range_m", &l->max_range_m);
  r.Required("range_noise_stddev_m", &l->range_noise_stddev_m);
  return r.Finish();
}

Status ReadStereo(YamlMapReader& parent, StereoIntrinsics* s) {
  YamlMapReader r(parent.Child("stereo", true), parent.context() + ".stereo", parent.file());
  r.Required("width_px", &s->width_px).Required("height_px", &s->height_px);
  r.Required("fx_px", &s->fx_px).Required("fy_px", &s->fy_px);
  r.Required("cx_px", &s->cx_px).Required("cy_px", &s->cy_px);
  r.Required("baseline_m", &s->baseline_m).Required("min_range_m", &s->min_range_m);
  r.Required("max_range_m", &s->max_range_m);
  r.Required("depth_noise_coeff_per_m", &s->depth_noise_coeff_per_m);
  return r.Finish();
}

Status ReadCalib(const std::string& path, RobotDataset* robot) {
  auto root = LoadYamlFile(path);
  if (!root.ok()) return root.status();
  YamlMapReader r(*root, "", path);
  std::string name, body_frame, sensor_frame;
  r.Required("robot", &name).Required("body_frame", &body_frame);
  r.Required("sensor_frame", &sensor_frame);
  const YAML::Node pose = r.Child("T_body_sensor", true);
  if (robot->sensor.kind == SensorKind::kLidar)
    CMAP_RETURN_IF_ERROR(ReadLidar(r, &robot->sensor.lidar));
  if (robot->sensor.kind == SensorKind::kStereo)
    CMAP_RETURN_IF_ERROR(ReadStereo(r, &robot->sensor.stereo));
  CMAP_RETURN_IF_ERROR(r.Finish());
  CMAP_RETURN_IF_ERROR(ReadPose(pose, "T_body_sensor", path, &robot->sensor.T_body_sensor));
  if (name != robot->name || body_frame != robot->body_frame ||
      sensor_frame != robot->sensor.frame) {
    return InvalidArgument(fmt::format(
        "{}: robot, body_frame or sensor_frame disagree with dataset.yaml for robot '{}'", path,
        robot->name));
  }
  return Status::Ok();
}

// Parses one data line of detections.csv (after the header).
Status ParseDetectionLine(const std::string& line, const std::string& where, RobotDetection* d) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (cells.size() != 9 + 21) {
    return InvalidArgument(
        fmt::format("{}: expected 30 comma-separated values, got {}", where, cells.size()));
  }
  double v[9 + 21];
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i == 1) continue;
    size_t used = 0;
    try {
      v[i] = std::stod(cells[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || !std::isfinite(v[i])) {
      return InvalidArgument(
          fmt::format("{}: value {} '{}' is not a number", where, i + 1, cells[i]));
    }
  }
  d->stamp_s = v[0];
  d->target = cells[1];
  const Eigen::Quaterniond q(v[8], v[5], v[6], v[7]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    return InvalidArgument(fmt::format("{}: quaternion norm {} is not 1", where, q.norm()));
  }
  d->T_observer_target = Pose3(q.normalized(), Eigen::Vector3d(v[2], v[3], v[4]));
  int k = 9;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) d->covariance(r, c) = d->covariance(c, r) = v[k++];
  // A singular covariance has no information matrix: refused here, where the line is known.
  if (auto information = InformationFromCovariance(d->covariance); !information.ok()) {
    return InvalidArgument(fmt::format("{}: {}", where, information.status().message()));
  }
  return Status::Ok();
}

Status ReadDetections(const std::string& path, RobotDataset* robot) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::string line;
  if (!std::getline(in, line) || line.rfind(kDetectionsHeader, 0) != 0) {
    return InvalidArgument(
        fmt::format("{}:1: expected the header '{},cov_00,...'", path, kDetectionsHeader));
  }
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    RobotDetection d;
    d.observer = robot->name;
    CMAP_RETURN_IF_ERROR(ParseDetectionLine(line, fmt::format("{}:{}", path, number), &d));
    robot->detections.push_back(d);
  }
  return Status::Ok();
}

Status ReadSensorEntry(YamlMapReader& parent, SensorCalib* sensor) {
  YamlMapReader r(parent.Child("sensor", true), parent.context() + ".sensor", parent.file());
  std::string kind, point_type;
  r.Required("kind", &kind).Required("frame", &sensor->frame).Required("rate_hz", &sensor->rate_hz);
  r.Required("point_type", &point_type);
  CMAP_RETURN_IF_ERROR(r.Finish());
  auto parsed = ParseSensorKind(kind);
  if (!parsed.ok())
    return InvalidArgument(fmt::format("{}: {}", r.Where("kind"), parsed.status().message()));
  sensor->kind = *parsed;
  const std::string expected = sensor->kind == SensorKind::kStereo ? "xyzrgb" : "xyz";
  if (point_type != expected || !(sensor->rate_hz > 0.0)) {
    return InvalidArgument(fmt::format("{}: point_type must be '{}' for a {} and rate_hz > 0",
                                       r.Where("point_type"), expected, kind));
  }
  return Status::Ok();
}

// A robot's entry in dataset.yaml. Format 1 requires T_world_odom and ground truth; format 2
// names its ground-truth file when it has one.
// `num_scans` is returned, not allocated: it is checked against scan_stamps.txt first.
StatusOr<RobotDataset> ReadRobotEntry(const YAML::Node& node, const std::string& context,
                                      const std::string& file, int version, std::string* groundtruth_file,
                                      int* num_scans) {
  RobotDataset robot;
  YamlMapReader r(node, context, file);
  r.Required("name", &robot.name).Required("id", &robot.id).Required("platform", &robot.platform);
  r.Required("num_scans", num_scans).Required("odom_frame", &robot.odom_frame);
  r.Required("body_frame", &robot.body_frame);
  CMAP_RETURN_IF_ERROR(ReadSensorEntry(r, &robot.sensor));
  const bool v1 = version == kDatasetFormatVersion1;
  *groundtruth_file = v1 ? "groundtruth.tum" : "";
  if (!v1) r.Optional("groundtruth", groundtruth_file);
  const YAML::Node pose = r.Child("T_world_odom", v1);
  CMAP_RETURN_IF_ERROR(r.Finish());
  if (pose.IsDefined()) {
    Pose3 T_world_odom;
    CMAP_RETURN_IF_ERROR(ReadPose(pose, context + ".T_world_odom", file, &T_world_odom));
    robot.T_world_odom = T_world_odom;
  }
  if (robot.name.empty() || robot.name == "." || robot.name == ".." ||
      robot.name.find('/') != std::string::npos || *num_scans < 0) {
    return InvalidArgument(
        fmt::format("{}: name must be a non-empty directory name and "
                    "num_scans >= 0",
                    r.Where("name")));
  }
  if (robot.id < 0 || robot.id >= kMaxRobots) {  // MakeKey's precondition (graph/key.h)
    return InvalidArgument(fmt::format("{}: robot id {} is not in [0, {}) (the graph keys' robot range)",
                                       r.Where("id"), robot.id, kMaxRobots));
  }
  if (groundtruth_file->find('/') != std::string::npos) {
    return InvalidArgument(fmt::format("{}: groundtruth must name a file in the robot's folder", r.Where("groundtruth")));
  }
  return robot;
}

// The scan stamps: scan_stamps.txt (format 2), or the odometry's, one per scan (format 1);
// only when there are `num_scans` of them are the scan paths made.
Status ReadScanStamps(const std::string& dataset_yaml, int version, int num_scans, RobotDataset* robot) {
  const size_t n = static_cast<size_t>(num_scans);
  if (version == kDatasetFormatVersion1) {
    if (robot->groundtruth.size() != n || robot->odometry.size() != n) {
      return InvalidArgument(fmt::format(
          "{}: num_scans {} of robot '{}' disagrees with groundtruth.tum ({}) / odometry.tum ({})",
          dataset_yaml, n, robot->name, robot->groundtruth.size(), robot->odometry.size()));
    }
    robot->scan_stamps = Stamps(robot->odometry);
    robot->scan_paths.resize(n);
    return CheckIncreasing(robot->scan_stamps, robot->directory + "/odometry.tum");
  }
  auto stamps = ReadStampLines(robot->directory + "/scan_stamps.txt");
  if (!stamps.ok()) return stamps.status();
  if (stamps->size() != n) {
    return InvalidArgument(fmt::format("{}: num_scans {} of robot '{}' disagrees with scan_stamps.txt ({})",
                                       dataset_yaml, n, robot->name, stamps->size()));
  }
  robot->scan_stamps = std::move(*stamps);
  robot->scan_paths.resize(n);
  if (robot->odometry.empty()) return InvalidArgument(robot->directory + "/odometry.tum: no poses");
  return CheckIncreasing(Stamps(robot->odometry), robot->directory + "/odometry.tum");
}

// Loads what dataset.yaml refers to for one robot and checks the counts agree.
Status ReadRobotFiles(const std::string& dir, int version, const std::string& groundtruth_file,
                      int num_scans, RobotDataset* robot) {
  robot->directory = (fs::path(dir) / robot->name).string();
  CMAP_RETURN_IF_ERROR(ReadCalib(robot->directory + "/calib.yaml", robot));
  if (!groundtruth_file.empty()) {
    auto gt = ReadTum(robot->directory + "/" + groundtruth_file);
    if (!gt.ok()) return gt.status();
    robot->groundtruth = std::move(*gt);
  }
  auto odom = ReadTum(robot->directory + "/odometry.tum");
  if (!odom.ok()) return odom.status();
  robot->odometry = std::move(*odom);
  CMAP_RETURN_IF_ERROR(ReadScanStamps(dir + "/dataset.yaml", version, num_scans, robot));
  for (size_t i = 0; i < robot->scan_paths.size(); ++i) {
    robot->scan_paths[i] = ScanPath(robot->directory, static_cast<int>(i));
    if (!fs::exists(robot->scan_paths[i])) {
      return NotFound(
          fmt::format("scan '{}' of robot '{}' is missing", robot->scan_paths[i], robot->name));
    }
  }
  return ReadDetections(robot->directory + "/detections.csv", robot);
}

}  // namespace

const char* SensorKindName(SensorKind kind) {
  return kind == SensorKind::kStereo ? "stereo" : "lidar";
}

StatusOr<SensorKind> ParseSensorKind(const std::string& name) {
  if (name == "lidar") return SensorKind::kLidar;
  if (name == "stereo") return SensorKind::kStereo;
  return InvalidArgument(fmt::format("sensor kind '{}' is not 'lidar' or 'stereo'", name));
}

Status WriteDatasetMetadata(const std::string& dir, const Dataset& dataset) {
  std::error_code ec;
  for (const auto& robot : dataset.robots) {
    const std::string robot_dir = (fs::path(dir) / robot.name).string();
    if (robot.scan_stamps.size() != robot.scan_paths.size()) {
      return InvalidArgument(fmt::format("robot '{}': {} scan stamps for {} scans", robot.name,
                                         robot.scan_stamps.size(), robot.scan_paths.size()));
    }
    CMAP_RETURN_IF_ERROR(CheckIncreasing(robot.scan_stamps, "robot '" + robot.name + "' scan stamps"));
    CMAP_RETURN_IF_ERROR(CheckIncreasing(Stamps(robot.odometry), "robot '" + robot.name + "' odometry stamps"));
    fs::create_directories(robot_dir + "/scans", ec);
    if (ec) return IoError(fmt::format("cannot create '{}/scans': {}", robot_dir, ec.message()));
    CMAP_RETURN_IF_ERROR(WriteFileAtomically(robot_dir + "/calib.yaml", CalibYaml(robot)));
    if (robot.has_groundtruth()) CMAP_RETURN_IF_ERROR(WriteTum(robot_dir + "/groundtruth.tum", robot.groundtruth));
    CMAP_RETURN_IF_ERROR(WriteTum(robot_dir + "/odometry.tum", robot.odometry));
    CMAP_RETURN_IF_ERROR(WriteFileAtomically(robot_dir + "/scan_stamps.txt", StampLines(robot.scan_stamps)));
    CMAP_RETURN_IF_ERROR(
        WriteFileAtomically(robot_dir + "/detections.csv", DetectionsCsv(robot.detections)));
  }
  return WriteFileAtomically((fs::path(dir) / "dataset.yaml").string(), DatasetYaml(dataset));
}

namespace {

StatusOr<Eigen::Vector3d> ReadVector3(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence() || node.size() != 3) return InvalidArgument(where + " must be a list of 3 numbers");
  Eigen::Vector3d v;
  try {
    for (int i = 0; i < 3; ++i) v[i] = node[i].as<double>();
  } catch (const YAML::Exception&) {
    return InvalidArgument(where + " must be a list of 3 numbers");
  }
  if (!v.allFinite()) return InvalidArgument(where + " must be finite");
  return v;
}

StatusOr<ReferenceBox> ReadReferenceBox(const YAML::Node& node, const std::string& path) {
  YamlMapReader r(node, "reference_box", path);
  double yaw_deg = 0.0;
  r.Required("yaw_deg", &yaw_deg);
  const YAML::Node center = r.Child("center_m", true), size = r.Child("size_m", true);
  CMAP_RETURN_IF_ERROR(r.Finish());
  ReferenceBox box;
  auto c = ReadVector3(center, r.Where("center_m"));
  if (!c.ok()) return c.status();
  auto s = ReadVector3(size, r.Where("size_m"));
  if (!s.ok()) return s.status();
  if (!(s->minCoeff() > 0)) return InvalidArgument(r.Where("size_m") + " must be positive");
  if (!std::isfinite(yaw_deg)) return InvalidArgument(r.Where("yaw_deg") + " must be finite");
  box.center_m = *c;
  box.size_m = *s;
  box.yaw_rad = yaw_deg * M_PI / 180.0;
  return box;
}

}  // namespace

StatusOr<Dataset> ReadDataset(const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.yaml").string();
  auto root = LoadYamlFile(path);
  if (!root.ok()) return root.status();
  Dataset dataset;
  YamlMapReader r(*root, "", path);
  r.Required("format_version", &dataset.format_version).Required("name", &dataset.name);
  r.Required("scenario", &dataset.scenario).Required("seed", &dataset.seed);
  r.Required("world_frame", &dataset.world_frame);
  r.Optional("groundtruth_elevation", &dataset.groundtruth_elevation);
  const YAML::Node box = r.Child("reference_box", false);
  const YAML::Node robots = r.Child("robots", true);
  CMAP_RETURN_IF_ERROR(r.Finish());
  if (box.IsDefined()) {
    auto read = ReadReferenceBox(box, path);
    if (!read.ok()) return read.status();
    dataset.reference_box = *read;
  }
  if (!dataset.groundtruth_elevation.empty() && !fs::exists(fs::path(dir) / dataset.groundtruth_elevation)) {
    return NotFound(fmt::format("{}: groundtruth_elevation '{}' does not exist in {}", path,
                                dataset.groundtruth_elevation, dir));
  }
  if (dataset.format_version != kDatasetFormatVersion && dataset.format_version != kDatasetFormatVersion1) {
    return InvalidArgument(fmt::format("{}: format_version {} is not one of the supported {} and {}", path,
                                       dataset.format_version, kDatasetFormatVersion1, kDatasetFormatVersion));
  }
  if (!robots.IsSequence() || robots.size() == 0) {
    return InvalidArgument(fmt::format("{}: robots must be a non-empty list", path));
  }
  for (size_t i = 0; i < robots.size(); ++i) {
    std::string groundtruth_file;
    int num_scans = 0;
    auto robot = ReadRobotEntry(robots[i], fmt::format("robots[{}]", i), path, dataset.format_version,
                                &groundtruth_file, &num_scans);
    if (!robot.ok()) return robot.status();
    for (const auto& other : dataset.robots) {
      if (other.name == robot->name || other.id == robot->id) {
        return InvalidArgument(
            fmt::format("{}: robots[{}] repeats the name or id of '{}'", path, i, other.name));
      }
    }
    CMAP_RETURN_IF_ERROR(ReadRobotFiles(dir, dataset.format_version, groundtruth_file, num_scans, &*robot));
    dataset.robots.push_back(std::move(*robot));
  }
  return dataset;
}

RobotDataset WithoutRecording(RobotDataset robot) {
  robot.T_world_odom.reset();
  robot.groundtruth.clear();
  robot.odometry.clear();
  robot.scan_paths.clear();
  robot.scan_stamps.clear();
  robot.detections.clear();
  return robot;
}

}  // namespace cmap
