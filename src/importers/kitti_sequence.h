// A KITTI odometry sequence folder, as the KITTI benchmark ships it, read and written:
//
//   SEQ/velodyne/NNNNNN.bin   one scan each: float32 x y z intensity, little-endian, in the
//                             velodyne frame (x forward, y left, z up), numbered from 0
//   SEQ/times.txt             one stamp per scan, seconds from the sequence start
//   SEQ/calib.txt             "P0:" .. "P3:" projections and "Tr:", the velodyne-to-camera-0
//                             transform T_cam0_velo as 12 numbers (3x4, row-major)
//   SEQ/poses.txt             optional ground truth: per scan, the pose of camera 0 in the
//                             first camera-0 frame, T_cam0first_cam0 as 12 numbers (3x4,
//                             row-major); camera frame x right, y down, z forward
//
// The reader checks the folder's shape and refuses, with a Status naming the file (and line),
// a missing times.txt, calib.txt or velodyne folder, a velodyne folder with no scans or a gap
// in its numbering, a .bin whose size is not a multiple of 16 bytes, counts that disagree
// (times vs scans vs poses), stamps that do not strictly increase, and a Tr or pose line that
// is not 12 finite numbers. Scans themselves are read one by one with ReadKittiScan.
// All functions are thread-safe (no shared state).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/dataset.h"

namespace cmap::importers {

struct KittiSequence {
  std::string directory;
  std::vector<std::string> scan_paths;  // SEQ/velodyne/NNNNNN.bin, index = scan number
  std::vector<double> stamps_s;         // one per scan, strictly increasing
  Pose3 T_cam0_velo;                    // calib.txt "Tr:", rotation re-orthonormalised
  // poses.txt, one per scan, when the folder has it: T_cam0first_cam0.
  std::optional<std::vector<Pose3>> T_cam0first_cam0;
};

// Reads the folder's stamps, calibration and poses and lists its scans (see the header
// comment for every refusal).
StatusOr<KittiSequence> ReadKittiSequence(const std::string& dir);

// The poses of a poses.txt held in `text` (`source` names it in messages): one 3x4 row-major
// transform of 12 finite numbers per non-blank line, the rotation projected onto SO(3) and
// refused when it is not one to 1e-3 (Frobenius). Fails naming source and line.
StatusOr<std::vector<Pose3>> ParseKittiPoses(const std::string& text, const std::string& source);

// The velodyne's ground truth in CMAP's z-up convention: T_velofirst_velo(i) =
// Tr^-1 * P_i * Tr with P_i = T_cam0first_cam0(i), Tr = T_cam0_velo. Its world frame is the
// velodyne frame at the pose that poses.txt calls identity (scan 0 in KITTI's files), so x
// forward, y left, z up at the start of the sequence.
std::vector<Pose3> VelodynePoses(const Pose3& T_cam0_velo,
                                 const std::vector<Pose3>& T_cam0first_cam0);

// One velodyne .bin as a cloud in the velodyne frame (the intensity column is dropped).
// Fails on a missing file or a size that is not a multiple of 16 bytes.
StatusOr<ScanCloud> ReadKittiScan(const std::string& path);
// Writes `cloud` as a .bin with intensity 0.
Status WriteKittiScan(const std::string& path, const ScanCloud& cloud);

// What WriteKittiSequence needs besides the robot: the calibration to write. The default
// Tr is KITTI's nominal axis change (camera x = -velo y, y = -velo z, z = velo x), offset as
// a real mount would be.
struct KittiWriteOptions {
  Pose3 T_cam0_velo = Pose3(
      (Eigen::Matrix3d() << 0, -1, 0, 0, 0, -1, 1, 0, 0).finished(), {-0.012, -0.054, -0.292});
};

// Writes one CMAP robot as a KITTI folder in `dir` (created if missing), the reverse of
// importing: its scans (read from scan_paths, in the sensor frame, which becomes the
// velodyne frame), its scan stamps in times.txt and, when it has ground truth, poses.txt as
// KITTI has it (camera 0 in the first scan's camera-0 frame) of T_world_body * T_body_sensor
// read at each scan stamp (io/trajectory_interpolation.h). Fails on an IO error, a stereo
// robot (KITTI's folder holds a lidar), no scans, or ground truth not spanning every scan
// stamp. Stamps and poses are written with 13 significant digits, enough to read back.
Status WriteKittiSequence(const std::string& dir, const RobotDataset& robot,
                          const KittiWriteOptions& options = {});

}  // namespace cmap::importers
