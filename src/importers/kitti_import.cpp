#include "importers/kitti_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "importers/kitti_sequence.h"
#include "io/dataset.h"
#include "simulation/random.h"

namespace cmap::importers {
namespace {

namespace fs = std::filesystem;

// The slice [from, to) of the sequence's scans.
struct Slice {
  int from = 0;
  int to = 0;
  int size() const { return to - from; }
};

StatusOr<Slice> CheckOptions(const KittiImportOptions& o, int num_scans) {
  const std::string& name = o.robot_name;
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
    return InvalidArgument(fmt::format("robot name '{}' cannot be a folder name", name));
  }
  std::string error;
  if (!o.odometry_noise.IsValid(&error)) return InvalidArgument(error);
  const Slice slice{o.from_scan, o.to_scan.value_or(num_scans)};
  if (slice.from < 0 || slice.to > num_scans || slice.from >= slice.to) {
    return InvalidArgument(fmt::format("--from {} --to {} is not a non-empty slice of the sequence's "
                                       "{} scans (from inclusive, to exclusive)",
                                       slice.from, slice.to, num_scans));
  }
  return slice;
}

// The dataset in `dir`, or a new one named after the folder; refuses a name or id taken.
StatusOr<Dataset> LoadOrStartDataset(const std::string& dir, const std::string& sequence_dir,
                                     const KittiImportOptions& o, int* robot_id) {
  Dataset dataset;
  if (fs::exists(fs::path(dir) / "dataset.yaml")) {
    auto read = ReadDataset(dir);
    if (!read.ok()) return read.status();
    dataset = std::move(*read);
    dataset.format_version = kDatasetFormatVersion;
  } else {
    dataset.name = fs::path(dir).lexically_normal().filename().string();
    if (dataset.name.empty()) dataset.name = fs::path(dir).lexically_normal().parent_path().filename().string();
    dataset.scenario = "KITTI odometry " + sequence_dir;
    dataset.seed = o.odometry_seed;
  }
  int highest = 0;
  for (const RobotDataset& r : dataset.robots) highest = std::max(highest, r.id);
  *robot_id = o.robot_id.value_or(highest + 1);
  for (const RobotDataset& r : dataset.robots) {
    if (r.name == o.robot_name) return InvalidArgument(fmt::format("{} already has a robot '{}'", dir, r.name));
    if (r.id == *robot_id) {
      return InvalidArgument(fmt::format("{} already has robot id {} (robot '{}')", dir, r.id, r.name));
    }
  }
  if (fs::exists(fs::path(dir) / o.robot_name)) {
    return FailedPrecondition(fmt::format("{} already exists but is no robot of the dataset; remove it first",
                                          (fs::path(dir) / o.robot_name).string()));
  }
  return dataset;
}

// A Velodyne HDL-64E, the sensor of every KITTI odometry sequence.
SensorCalib KittiLidar(const std::string& robot, const std::vector<double>& stamps) {
  SensorCalib s;
  s.kind = SensorKind::kLidar;
  s.frame = robot + "/velodyne";
  s.rate_hz = stamps.size() > 1 ? (stamps.size() - 1) / (stamps.back() - stamps.front()) : 10.0;
  s.T_body_sensor = Pose3::Identity();
  s.lidar.num_beams = 64;
  s.lidar.vertical_min_deg = -24.8;
  s.lidar.vertical_max_deg = 2.0;
  s.lidar.columns = 2083;
  s.lidar.min_range_m = 0.9;
  s.lidar.max_range_m = 120.0;
  s.lidar.range_noise_stddev_m = 0.02;
  return s;
}

// The part of `odometry` that spans [first, last]: from the last sample at or before `first`
// to the first at or after `last`.
StatusOr<Trajectory> OdometrySpanning(const Trajectory& odometry, double first, double last,
                                      const std::string& path) {
  const auto before = [](const StampedPose& p, double t) { return p.stamp_s < t; };
  auto begin = std::lower_bound(odometry.begin(), odometry.end(), first, before);
  auto end = std::lower_bound(odometry.begin(), odometry.end(), last, before);
  if (begin != odometry.end() && begin->stamp_s > first && begin != odometry.begin()) --begin;
  if (odometry.empty() || odometry.front().stamp_s > first || end == odometry.end()) {
    return InvalidArgument(fmt::format("{}: odometry does not span the scans' stamps {} to {}", path, first, last));
  }
  return Trajectory(begin, end + 1);
}

// Ground truth and odometry of the slice (see the header for where each comes from).
Status AddTrajectories(const KittiSequence& seq, const Slice& slice, const KittiImportOptions& o,
                       RobotDataset* robot) {
  if (seq.T_cam0first_cam0) {
    const std::vector<Pose3> T_world_velo = VelodynePoses(seq.T_cam0_velo, *seq.T_cam0first_cam0);
    for (int i = slice.from; i < slice.to; ++i) robot->groundtruth.push_back({seq.stamps_s[i], T_world_velo[i]});
  }
  if (!o.odometry_tum.empty()) {
    auto odometry = ReadTum(o.odometry_tum);
    if (!odometry.ok()) return odometry.status();
    auto span = OdometrySpanning(*odometry, robot->scan_stamps.front(), robot->scan_stamps.back(), o.odometry_tum);
    if (!span.ok()) return span.status();
    robot->odometry = std::move(*span);
    return Status::Ok();
  }
  if (!robot->has_groundtruth()) {
    return FailedPrecondition(fmt::format(
        "{}: KITTI gives no odometry, so the synthetic odometry needs the ground truth in poses.txt, "
        "which is missing (or give an odometry file with --odometry-tum)", seq.directory));
  }
  sim::Rng rng(sim::DeriveSeed(o.odometry_seed, {uint64_t(robot->id)}));
  sim::OdometryResult odometry = sim::SimulateOdometry(robot->groundtruth, o.odometry_noise, rng);
  robot->T_world_odom = odometry.T_world_odom;
  robot->odometry = std::move(odometry.odometry);
  return Status::Ok();
}

Status WriteScans(const KittiSequence& seq, const Slice& slice, const KittiImportOptions& o,
                  RobotDataset* robot) {
  std::error_code ec;
  fs::create_directories(fs::path(robot->directory) / "scans", ec);
  if (ec) return IoError(fmt::format("cannot create {}/scans: {}", robot->directory, ec.message()));
  for (int i = slice.from; i < slice.to; ++i) {
    auto cloud = ReadKittiScan(seq.scan_paths[i]);
    if (!cloud.ok()) return cloud.status();
    robot->scan_paths.push_back(ScanPath(robot->directory, i - slice.from));
    CMAP_RETURN_IF_ERROR(WriteScan(robot->scan_paths.back(), *cloud));
    if (o.progress) o.progress(i - slice.from + 1, slice.size());
  }
  return Status::Ok();
}

// Steps 3-5 of ImportKittiSequence, which removes the robot folder when they fail.
Status BuildAndWriteRobot(const KittiSequence& seq, const Slice& slice, const KittiImportOptions& o,
                          RobotDataset* robot) {
  robot->scan_stamps.assign(seq.stamps_s.begin() + slice.from, seq.stamps_s.begin() + slice.to);
  robot->sensor = KittiLidar(robot->name, robot->scan_stamps);
  CMAP_RETURN_IF_ERROR(AddTrajectories(seq, slice, o, robot));
  return WriteScans(seq, slice, o, robot);
}

}  // namespace

StatusOr<KittiImportSummary> ImportKittiSequence(const std::string& sequence_dir, const std::string& dataset_dir,
                                                 const KittiImportOptions& options) {
  // 1. Read and check the folder and the slice.
  auto seq = ReadKittiSequence(sequence_dir);
  if (!seq.ok()) return seq.status();
  auto slice = CheckOptions(options, static_cast<int>(seq->scan_paths.size()));
  if (!slice.ok()) return slice.status();
  // 2. The dataset it joins, and the robot's identity.
  KittiImportSummary summary;
  summary.created_dataset = !fs::exists(fs::path(dataset_dir) / "dataset.yaml");
  auto dataset = LoadOrStartDataset(dataset_dir, sequence_dir, options, &summary.robot_id);
  if (!dataset.ok()) return dataset.status();
  RobotDataset robot;
  robot.name = options.robot_name;
  robot.id = summary.robot_id;
  robot.platform = "KITTI car (Velodyne HDL-64E)";
  robot.directory = (fs::path(dataset_dir) / robot.name).string();
  robot.odom_frame = robot.name + "/odom";
  robot.body_frame = robot.name + "/base_link";  // coincides with the velodyne frame
  // 3.-5. Stamps, calibration, trajectories and scans; then the metadata with the new robot.
  Status written = BuildAndWriteRobot(*seq, *slice, options, &robot);
  if (written.ok()) {
    dataset->robots.push_back(robot);
    written = WriteDatasetMetadata(dataset_dir, *dataset);
  }
  if (!written.ok()) {
    std::error_code ec;
    fs::remove_all(robot.directory, ec);
    return written;
  }
  summary.scans = slice->size();
  summary.first_stamp_s = robot.scan_stamps.front();
  summary.last_stamp_s = robot.scan_stamps.back();
  summary.has_groundtruth = robot.has_groundtruth();
  summary.synthetic_odometry = options.odometry_tum.empty();
  return summary;
}

}  // namespace cmap::importers
