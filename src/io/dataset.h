// The CMAP multi-robot dataset format (docs/DATASET.md): what `cmap sim` writes and what
// `cmap-peer --data` plays back, so a real dataset converted to it runs unchanged.
//
//   DIR/dataset.yaml              robots, sensors, rates, frames
//   DIR/<robot>/calib.yaml        T_body_sensor and sensor intrinsics
//   DIR/<robot>/groundtruth.tum   T_world_body at its own stamps (optional; evaluation only)
//   DIR/<robot>/odometry.tum      T_odom_body at its own stamps and rate
//   DIR/<robot>/scan_stamps.txt   the stamp of each scan, one per line (format 2)
//   DIR/<robot>/scans/NNNNNN.pcd  binary PCD in the sensor frame (XYZ lidar, XYZRGB stereo)
//   DIR/<robot>/detections.csv    relative poses of other robots seen by this one
//
// Format 2 (written): scans, odometry, ground truth and detections each on their own stamps
// and rates, on a clock of the robot's (UNIX seconds are normal). Format 1 (still read): line
// i of groundtruth.tum and odometry.tum and scan i share one stamp, clocks start at 0; its
// scan stamps are read as the odometry's. Lengths are metres, angles radians unless a name
// says _deg, stamps seconds. Poses follow T_a_b (maps b into a).
//
// Every reader returns a Status naming the offending file (and key or line) for a missing
// file, a malformed or unknown YAML key, an inconsistent count or a missing scan; nothing
// half-read is returned. All functions are thread-safe (no shared state); writers are not
// atomic across files, but each file is written atomically.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/trajectory_io.h"

namespace cmap {

// The version WriteDatasetMetadata writes; ReadDataset also reads kDatasetFormatVersion1.
inline constexpr int kDatasetFormatVersion = 2;
inline constexpr int kDatasetFormatVersion1 = 1;

enum class SensorKind { kLidar, kStereo };
// "lidar" / "stereo", the spelling used in dataset.yaml and scenario files.
const char* SensorKindName(SensorKind kind);
StatusOr<SensorKind> ParseSensorKind(const std::string& name);

// A rotating multi-beam lidar: beams evenly spaced in elevation, columns evenly in azimuth
// over 360 degrees. Points are in the sensor frame: x forward, y left, z up.
struct LidarIntrinsics {
  int num_beams = 16;
  double vertical_min_deg = -15.0;
  double vertical_max_deg = 15.0;
  int columns = 1800;  // azimuth samples per revolution (0.2 deg at 1800)
  double min_range_m = 0.5;
  double max_range_m = 100.0;
  double range_noise_stddev_m = 0.03;
};

// A pinhole stereo depth camera in the optical frame: z forward, x right, y down.
// Depth noise stddev = depth_noise_coeff_per_m * depth^2 (stereo disparity error).
struct StereoIntrinsics {
  int width_px = 160;
  int height_px = 100;
  double fx_px = 95.0;
  double fy_px = 95.0;
  double cx_px = 80.0;
  double cy_px = 50.0;
  double baseline_m = 0.21;
  double min_range_m = 0.5;
  double max_range_m = 30.0;
  double depth_noise_coeff_per_m = 0.0004;
};

// One robot's exteroceptive sensor. Only the intrinsics matching `kind` are meaningful.
struct SensorCalib {
  SensorKind kind = SensorKind::kLidar;
  std::string frame;      // e.g. "reu1/lidar"
  double rate_hz = 10.0;  // scans per second
  Pose3 T_body_sensor;
  LidarIntrinsics lidar;
  StereoIntrinsics stereo;
};

// A relative pose of robot `target` measured by robot `observer` at `stamp_s`:
// T_observer_target = T_true * ExpSE3(xi), xi ~ N(0, covariance), tangent order
// [translation; rotation] (see geometry/pose3.h). Both in body frames.
struct RobotDetection {
  double stamp_s = 0.0;
  std::string observer;
  std::string target;
  Pose3 T_observer_target;
  Matrix6d covariance = Matrix6d::Identity();
};

struct RobotDataset {
  std::string name;       // unique in the dataset, also the directory name
  int id = 0;             // unique robot id (graph key prefix)
  std::string platform;   // free text, e.g. "SherpaTT-like"
  std::string directory;  // DIR/<name> as read, or as it will be written
  std::string odom_frame;
  std::string body_frame;
  SensorCalib sensor;
  // Ground truth, for evaluation only, never for estimation; a real recording
  // may have neither.
  std::optional<Pose3> T_world_odom;
  Trajectory groundtruth;               // T_world_body at its own stamps; empty: none
  Trajectory odometry;                  // T_odom_body at its own stamps, increasing
  std::vector<std::string> scan_paths;  // DIR/<name>/scans/NNNNNN.pcd
  std::vector<double> scan_stamps;      // one per scan_paths, strictly increasing
  std::vector<RobotDetection> detections;  // observer == name

  bool has_groundtruth() const { return !groundtruth.empty(); }
};

// `robot` without what it recorded (odometry, scans, detections, ground truth): its name,
// id, frames and calibration, for a robot whose data arrives live (cmap-peer --live).
RobotDataset WithoutRecording(RobotDataset robot);

// A box standing on the terrain whose true pose and size are known (the seed
// paper's reference object), for scoring maps: how much of its shape survives.
// World frame; evaluation only, like ground truth. yaw_rad turns the box's x
// side from world x towards world y.
struct ReferenceBox {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  // the box's centre, not its base
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();    // full side lengths along its x, y, z
  double yaw_rad = 0.0;
};

struct Dataset {
  int format_version = kDatasetFormatVersion;
  std::string name;
  std::string scenario;  // the scenario file it was made from, or the source of real data
  uint64_t seed = 0;
  std::string world_frame = "world";
  std::vector<RobotDataset> robots;
  // Ground truth for scoring maps (absent for a real recording): the reference
  // box, and the true terrain as a GeoTIFF height grid in DIR (a file name,
  // empty when the dataset has none).
  std::optional<ReferenceBox> reference_box;
  std::string groundtruth_elevation;
};

// A scan as plain arrays. `rgb` is empty (0 columns) for XYZ clouds, else one column per point.
struct ScanCloud {
  Eigen::Matrix3Xf xyz;
  Eigen::Matrix<uint8_t, 3, Eigen::Dynamic> rgb;
  bool has_rgb() const { return rgb.cols() > 0; }
};

// Reads DIR/dataset.yaml and every robot's calib, trajectories and detections, and checks that
// every scan file exists. Scans themselves are not loaded (use ReadScan on scan_paths).
StatusOr<Dataset> ReadDataset(const std::string& dir);

// Writes dataset.yaml (format 2) and, per robot, calib.yaml, odometry.tum, scan_stamps.txt,
// detections.csv and, when it has one, groundtruth.tum. Scans are written separately with
// WriteScan (they are produced one by one). Creates DIR and DIR/<robot>/scans as needed.
// Fails on an IO error, when scan_stamps and scan_paths differ in length, or when the scan
// or odometry stamps are not strictly increasing.
Status WriteDatasetMetadata(const std::string& dir, const Dataset& dataset);

// The path of scan `index` of the robot whose directory is `robot_dir`.
std::string ScanPath(const std::string& robot_dir, int index);

// Binary PCD v0.7, little-endian, fields x y z [rgb], unorganised (HEIGHT 1).
Status WriteScan(const std::string& path, const ScanCloud& cloud);
// Reads PCD with DATA binary or ascii, fields x y z (float32) and optionally rgb or rgba
// (4 bytes, packed 0x00RRGGBB); other fields are skipped. binary_compressed is rejected.
StatusOr<ScanCloud> ReadScan(const std::string& path);

}  // namespace cmap
