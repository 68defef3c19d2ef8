#include "importers/kitti_sequence.h"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/trajectory_interpolation.h"
#include "io/trajectory_io.h"

namespace cmap::importers {
namespace {

namespace fs = std::filesystem;

constexpr int kBytesPerPoint = 16;  // float32 x, y, z, intensity

std::string VelodynePath(const std::string& dir, int index) {
  return (fs::path(dir) / "velodyne" / fmt::format("{:06d}.bin", index)).string();
}

// The non-blank lines of `text` with their 1-based line numbers.
std::vector<std::pair<int, std::string>> Lines(const std::string& text) {
  std::vector<std::pair<int, std::string>> lines;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.emplace_back(number, line);
  }
  return lines;
}

// Exactly `count` finite numbers separated by white space, or nothing.
std::optional<std::vector<double>> Numbers(const std::string& text, size_t count) {
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
    values.push_back(v);
  }
  if (values.size() != count) return std::nullopt;
  return values;
}

// A 3x4 row-major transform; its rotation is projected onto SO(3) because KITTI's files hold
// rotations orthonormal only to their printed digits.
StatusOr<Pose3> ParseTransform(const std::string& text, const std::string& where) {
  const auto v = Numbers(text, 12);
  if (!v) return InvalidArgument(where + ": expected 12 numbers (a 3x4 row-major transform)");
  Eigen::Matrix3d M;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M(r, c) = (*v)[4 * r + c];
    t[r] = (*v)[4 * r + 3];
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0 || (M - R).norm() > 1e-3) {
    return InvalidArgument(where + ": the left 3x3 block is not a rotation");
  }
  return Pose3(R, t);
}

StatusOr<std::vector<std::string>> ListScans(const std::string& dir) {
  const fs::path folder = fs::path(dir) / "velodyne";
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return NotFound(fmt::format("{} is missing (no velodyne scans)", folder.string()));
  int count = 0;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".bin") ++count;
  }
  if (ec) return IoError(fmt::format("cannot list {}: {}", folder.string(), ec.message()));
  if (count == 0) return NotFound(fmt::format("{} holds no .bin scans", folder.string()));
  std::vector<std::string> paths;
  for (int i = 0; i < count; ++i) {
    paths.push_back(VelodynePath(dir, i));
    if (!fs::is_regular_file(paths.back(), ec)) {
      return NotFound(fmt::format("{} is missing: scans must be numbered 0 to {} without gaps",
                                  paths.back(), count - 1));
    }
    const uintmax_t bytes = fs::file_size(paths.back(), ec);
    if (ec || bytes % kBytesPerPoint != 0) {
      return InvalidArgument(fmt::format("{}: {} bytes is not a multiple of {} (float32 x y z intensity)",
                                         paths.back(), bytes, kBytesPerPoint));
    }
  }
  return paths;
}

StatusOr<std::vector<double>> ReadTimes(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return NotFound(fmt::format("{} is missing (one stamp per scan)", path));
  std::vector<double> stamps;
  for (const auto& [number, line] : Lines(*text)) {
    const auto v = Numbers(line, 1);
    if (!v) return InvalidArgument(fmt::format("{}:{}: expected one stamp in seconds", path, number));
    if (!stamps.empty() && !((*v)[0] > stamps.back())) {
      return InvalidArgument(fmt::format("{}:{}: stamp {} does not increase on the previous {}", path,
                                         number, (*v)[0], stamps.back()));
    }
    stamps.push_back((*v)[0]);
  }
  return stamps;
}

StatusOr<Pose3> ReadTr(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return NotFound(fmt::format("{} is missing (needs the Tr: velodyne-to-camera line)", path));
  for (const auto& [number, line] : Lines(*text)) {
    const size_t start = line.find_first_not_of(" \t");
    if (line.compare(start, 3, "Tr:") != 0) continue;
    return ParseTransform(line.substr(start + 3), fmt::format("{}:{}: Tr", path, number));
  }
  return InvalidArgument(fmt::format("{}: no 'Tr:' line (the velodyne-to-camera-0 transform)", path));
}

}  // namespace

StatusOr<std::vector<Pose3>> ParseKittiPoses(const std::string& text, const std::string& source) {
  std::vector<Pose3> poses;
  for (const auto& [number, line] : Lines(text)) {
    auto pose = ParseTransform(line, fmt::format("{}:{}", source, number));
    if (!pose.ok()) return pose.status();
    poses.push_back(*pose);
  }
  return poses;
}

namespace {

StatusOr<std::vector<Pose3>> ReadPoses(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseKittiPoses(*text, path);
}

}  // namespace

StatusOr<KittiSequence> ReadKittiSequence(const std::string& dir) {
  KittiSequence seq;
  seq.directory = dir;
  auto times = ReadTimes((fs::path(dir) / "times.txt").string());
  if (!times.ok()) return times.status();
  auto tr = ReadTr((fs::path(dir) / "calib.txt").string());
  if (!tr.ok()) return tr.status();
  auto scans = ListScans(dir);
  if (!scans.ok()) return scans.status();
  seq.stamps_s = std::move(*times);
  seq.T_cam0_velo = *tr;
  seq.scan_paths = std::move(*scans);
  if (seq.stamps_s.size() != seq.scan_paths.size()) {
    return InvalidArgument(fmt::format("{}: times.txt has {} stamps but velodyne/ has {} scans", dir,
                                       seq.stamps_s.size(), seq.scan_paths.size()));
  }
  const std::string poses_path = (fs::path(dir) / "poses.txt").string();
  if (fs::exists(poses_path)) {
    auto poses = ReadPoses(poses_path);
    if (!poses.ok()) return poses.status();
    if (poses->size() != seq.scan_paths.size()) {
      return InvalidArgument(fmt::format("{}: {} poses for {} scans", poses_path, poses->size(),
                                         seq.scan_paths.size()));
    }
    seq.T_cam0first_cam0 = std::move(*poses);
  }
  return seq;
}

std::vector<Pose3> VelodynePoses(const Pose3& T_cam0_velo, const std::vector<Pose3>& T_cam0first_cam0) {
  const Pose3 T_velo_cam0 = T_cam0_velo.Inverse();
  std::vector<Pose3> T_velofirst_velo;
  T_velofirst_velo.reserve(T_cam0first_cam0.size());
  for (const Pose3& P : T_cam0first_cam0) T_velofirst_velo.push_back(T_velo_cam0 * P * T_cam0_velo);
  return T_velofirst_velo;
}

// KITTI's .bin is little-endian float32; reading it as memory is only right on such a host.
static_assert(std::endian::native == std::endian::little, "KITTI scans are read as little-endian memory");

StatusOr<ScanCloud> ReadKittiScan(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(fmt::format("cannot open {}", path));
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return IoError(fmt::format("error reading {}", path));
  if (bytes.size() % kBytesPerPoint != 0) {
    return InvalidArgument(fmt::format("{}: {} bytes is not a multiple of {} (float32 x y z intensity)", path,
                                       bytes.size(), kBytesPerPoint));
  }
  const size_t n = bytes.size() / kBytesPerPoint;
  ScanCloud cloud;
  cloud.xyz.resize(3, static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    float xyzi[4];
    std::memcpy(xyzi, bytes.data() + i * kBytesPerPoint, sizeof(xyzi));
    cloud.xyz.col(static_cast<Eigen::Index>(i)) << xyzi[0], xyzi[1], xyzi[2];
  }
  return cloud;
}

Status WriteKittiScan(const std::string& path, const ScanCloud& cloud) {
  std::string bytes(static_cast<size_t>(cloud.xyz.cols()) * kBytesPerPoint, '\0');
  for (Eigen::Index i = 0; i < cloud.xyz.cols(); ++i) {
    const float xyzi[4] = {cloud.xyz(0, i), cloud.xyz(1, i), cloud.xyz(2, i), 0.f};
    std::memcpy(bytes.data() + i * kBytesPerPoint, xyzi, sizeof(xyzi));
  }
  return WriteFileAtomically(path, bytes);
}

namespace {

std::string TransformLine(const Pose3& T) {
  const Eigen::Matrix4d M = T.Matrix();
  std::string line;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) line += fmt::format("{:.12e}{}", M(r, c), r == 2 && c == 3 ? "\n" : " ");
  return line;
}

// KITTI's calib.txt: the camera projections (sequence 00's, which nothing here reads) and Tr.
std::string CalibText(const Pose3& T_cam0_velo) {
  const std::string P0 = "7.188560e+02 0 6.071928e+02 0 0 7.188560e+02 1.852157e+02 0 0 0 1 0\n";
  const std::string P1 = "7.188560e+02 0 6.071928e+02 -3.861448e+02 0 7.188560e+02 1.852157e+02 0 0 0 1 0\n";
  return "P0: " + P0 + "P1: " + P1 + "P2: " + P0 + "P3: " + P1 + "Tr: " + TransformLine(T_cam0_velo);
}

StatusOr<std::string> PosesText(const RobotDataset& robot, const Pose3& T_cam0_velo) {
  constexpr double kAnyGap = std::numeric_limits<double>::infinity();
  std::string text;
  Pose3 T_cam0first_world;
  for (size_t i = 0; i < robot.scan_stamps.size(); ++i) {
    auto T_world_body = PoseAt(robot.groundtruth, robot.scan_stamps[i], kAnyGap);
    if (!T_world_body.ok()) return T_world_body.status();
    const Pose3 T_world_cam0 = *T_world_body * robot.sensor.T_body_sensor * T_cam0_velo.Inverse();
    if (i == 0) T_cam0first_world = T_world_cam0.Inverse();
    text += TransformLine(T_cam0first_world * T_world_cam0);
  }
  return text;
}

}  // namespace

Status WriteKittiSequence(const std::string& dir, const RobotDataset& robot, const KittiWriteOptions& options) {
  if (robot.sensor.kind != SensorKind::kLidar) {
    return InvalidArgument(fmt::format("robot '{}' has a stereo camera; a KITTI folder holds a lidar", robot.name));
  }
  if (robot.scan_paths.empty()) return InvalidArgument(fmt::format("robot '{}' has no scans", robot.name));
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "velodyne", ec);
  if (ec) return IoError(fmt::format("cannot create {}/velodyne: {}", dir, ec.message()));
  for (size_t i = 0; i < robot.scan_paths.size(); ++i) {
    auto cloud = ReadScan(robot.scan_paths[i]);
    if (!cloud.ok()) return cloud.status();
    CMAP_RETURN_IF_ERROR(WriteKittiScan(VelodynePath(dir, static_cast<int>(i)), *cloud));
  }
  std::string times;
  for (double t : robot.scan_stamps) times += fmt::format("{:.12e}\n", t);
  CMAP_RETURN_IF_ERROR(WriteFileAtomically((fs::path(dir) / "times.txt").string(), times));
  CMAP_RETURN_IF_ERROR(WriteFileAtomically((fs::path(dir) / "calib.txt").string(), CalibText(options.T_cam0_velo)));
  if (!robot.has_groundtruth()) return Status::Ok();
  auto poses = PosesText(robot, options.T_cam0_velo);
  if (!poses.ok()) return poses.status();
  return WriteFileAtomically((fs::path(dir) / "poses.txt").string(), *poses);
}

}  // namespace cmap::importers
