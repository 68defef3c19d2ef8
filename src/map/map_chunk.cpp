#include "map/map_chunk.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "map/internal/grid_index.h"

namespace cmap::map {
namespace {

using internal::GridHash;

Status Reject(MapRejection reason, MapRejection* out, const std::string& message) {
  if (out) *out = reason;
  return InvalidArgument(fmt::format("{}: {}", MapRejectionName(reason), message));
}

// The first non-finite or too distant point, as a rejection; OK when none.
Status CheckPoints(const MapChunk& chunk, const MapChunkLimits& limits, MapRejection* reason) {
  const double max_range_sq = limits.max_point_range_m * limits.max_point_range_m;
  for (int i = 0; i < chunk.size(); ++i) {
    const Eigen::Vector3f p = chunk.points_in_keyframe.col(i);
    if (!p.allFinite()) {
      return Reject(MapRejection::kNonFinitePoint, reason,
                    fmt::format("chunk {} point {} is ({}, {}, {})", KeyToString(chunk.keyframe), i,
                                p.x(), p.y(), p.z()));
    }
    if (p.cast<double>().squaredNorm() > max_range_sq) {
      return Reject(
          MapRejection::kPointTooFar, reason,
          fmt::format("chunk {} point {} is {:.1f} m from the keyframe (limit {} m)",
                      KeyToString(chunk.keyframe), i, p.norm(), limits.max_point_range_m));
    }
  }
  return Status::Ok();
}

struct VoxelSum {
  Eigen::Vector3d xyz_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d rgb_sum = Eigen::Vector3d::Zero();
  int count = 0;
};
using VoxelSums = std::unordered_map<std::uint64_t, VoxelSum, GridHash>;

// Step 1 for one scan: its points within range of its origin, into the keyframe frame.
void AccumulateScan(const ScanInKeyframe& s, const MapChunkOptions& options, bool with_rgb,
                    VoxelSums& sums) {
  const double inverse_size = 1.0 / options.voxel_size_m;
  const double min_sq = options.min_range_m * options.min_range_m;
  const double max_sq = options.max_range_m * options.max_range_m;
  const Eigen::Matrix3d R = s.T_keyframe_scan.R();
  const Eigen::Vector3d& t = s.T_keyframe_scan.translation;
  for (Eigen::Index i = 0; i < s.scan->xyz.cols(); ++i) {
    const Eigen::Vector3d p_scan = s.scan->xyz.col(i).cast<double>();
    const double range_sq = p_scan.squaredNorm();
    if (!p_scan.allFinite() || range_sq < min_sq || range_sq > max_sq) continue;
    const Eigen::Vector3d p_keyframe = R * p_scan + t;
    VoxelSum& v = sums[internal::PackVoxel(internal::VoxelOf(p_keyframe, inverse_size))];
    v.xyz_sum += p_keyframe;
    if (with_rgb) v.rgb_sum += s.scan->rgb.col(i).cast<double>();
    ++v.count;
  }
}

Status CheckScans(std::span<const ScanInKeyframe> scans) {
  for (size_t i = 0; i < scans.size(); ++i) {
    if (!scans[i].scan) return InvalidArgument(fmt::format("scan {} is null", i));
    CMAP_RETURN_IF_ERROR(
        ValidatePose(scans[i].T_keyframe_scan, fmt::format("T_keyframe_scan {}", i)));
    const ScanCloud& c = *scans[i].scan;
    if (c.has_rgb() && c.rgb.cols() != c.xyz.cols()) {
      return InvalidArgument(
          fmt::format("scan {} has {} colours for {} points", i, c.rgb.cols(), c.xyz.cols()));
    }
  }
  return Status::Ok();
}

}  // namespace

const char* MapRejectionName(MapRejection reason) {
  switch (reason) {
    case MapRejection::kEmpty:
      return "empty";
    case MapRejection::kNonFinitePoint:
      return "non_finite_point";
    case MapRejection::kPointTooFar:
      return "point_too_far";
    case MapRejection::kVoxelSizeOutOfRange:
      return "voxel_size_out_of_range";
    case MapRejection::kTooManyPoints:
      return "too_many_points";
    case MapRejection::kRgbSizeMismatch:
      return "rgb_size_mismatch";
    case MapRejection::kRobotKeyMismatch:
      return "robot_key_mismatch";
    case MapRejection::kDuplicateChunk:
      return "duplicate_chunk";
    case MapRejection::kInvalidPose:
      return "invalid_pose";
    case MapRejection::kUnknownKeyframe:
      return "unknown_keyframe";
  }
  return "unknown";
}

std::int64_t RejectionCounts::total() const {
  std::int64_t sum = 0;
  for (const auto c : counts_) sum += c;
  return sum;
}

bool MapChunkLimits::IsValid(std::string* why) const {
  std::string message;
  if (!(min_voxel_size_m > 0.0))
    message = "limits.min_voxel_size_m must be > 0";
  else if (!(max_voxel_size_m >= min_voxel_size_m))
    message = "limits.max_voxel_size_m must be >= min_voxel_size_m";
  else if (max_points < 1)
    message = "limits.max_points must be >= 1";
  else if (!(max_point_range_m > 0.0) || max_point_range_m > 50000.0)
    message = "limits.max_point_range_m must be in (0, 50000]";
  if (why) *why = message;
  return message.empty();
}

Status ValidateMapChunk(const MapChunk& chunk, const MapChunkLimits& limits, MapRejection* reason) {
  const std::string name = KeyToString(chunk.keyframe);
  if (chunk.size() == 0) return Reject(MapRejection::kEmpty, reason, "chunk " + name);
  CMAP_RETURN_IF_ERROR(CheckPoints(chunk, limits, reason));
  if (!(chunk.voxel_size_m >= limits.min_voxel_size_m &&
        chunk.voxel_size_m <= limits.max_voxel_size_m)) {
    return Reject(MapRejection::kVoxelSizeOutOfRange, reason,
                  fmt::format("chunk {} voxel_size_m {} outside [{}, {}]", name, chunk.voxel_size_m,
                              limits.min_voxel_size_m, limits.max_voxel_size_m));
  }
  if (chunk.size() > limits.max_points) {
    return Reject(
        MapRejection::kTooManyPoints, reason,
        fmt::format("chunk {} has {} points (limit {})", name, chunk.size(), limits.max_points));
  }
  if (chunk.has_rgb() && chunk.rgb.cols() != chunk.points_in_keyframe.cols()) {
    return Reject(
        MapRejection::kRgbSizeMismatch, reason,
        fmt::format("chunk {} has {} colours for {} points", name, chunk.rgb.cols(), chunk.size()));
  }
  const auto key_robot = KeyRobot(chunk.keyframe);
  if (key_robot && *key_robot != chunk.robot) {
    return Reject(MapRejection::kRobotKeyMismatch, reason,
                  fmt::format("chunk {} claims robot {}", name, chunk.robot));
  }
  return Status::Ok();
}

Status ValidatePose(const Pose3& T, const std::string& what) {
  if (T.IsValid(1e-6)) return Status::Ok();
  return InvalidArgument(fmt::format("{}: {} has quaternion norm {} or a non-finite value",
                                     MapRejectionName(MapRejection::kInvalidPose), what,
                                     T.rotation.norm()));
}

bool MapChunkOptions::IsValid(std::string* why) const {
  std::string message;
  if (!(voxel_size_m > 0.0))
    message = "chunk.voxel_size_m must be > 0";
  else if (!(min_range_m >= 0.0))
    message = "chunk.min_range_m must be >= 0";
  else if (!(max_range_m > min_range_m))
    message = "chunk.max_range_m must exceed min_range_m";
  if (why) *why = message;
  return message.empty();
}

StatusOr<MapChunk> BuildMapChunk(RobotId robot, Key keyframe, double stamp_s,
                                 std::span<const ScanInKeyframe> scans,
                                 const MapChunkOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  CMAP_RETURN_IF_ERROR(CheckScans(scans));
  const bool with_rgb = !scans.empty() && std::all_of(scans.begin(), scans.end(),
                                                      [](auto& s) { return s.scan->has_rgb(); });
  // Step 1: every scan's points in range, into the keyframe frame, summed per voxel.
  VoxelSums sums;
  for (const auto& s : scans) AccumulateScan(s, options, with_rgb, sums);
  if (sums.empty()) {
    return Reject(MapRejection::kEmpty, nullptr,
                  fmt::format("no finite point within range for chunk {}", KeyToString(keyframe)));
  }
  // Step 2: one centroid per voxel, in a fixed order.
  std::vector<std::uint64_t> voxels;
  voxels.reserve(sums.size());
  for (const auto& [key, sum] : sums) voxels.push_back(key);
  std::sort(voxels.begin(), voxels.end());
  MapChunk chunk{robot, keyframe, stamp_s, options.voxel_size_m, {}, {}};
  chunk.points_in_keyframe.resize(3, static_cast<Eigen::Index>(voxels.size()));
  if (with_rgb) chunk.rgb.resize(3, static_cast<Eigen::Index>(voxels.size()));
  for (size_t i = 0; i < voxels.size(); ++i) {
    const VoxelSum& v = sums.at(voxels[i]);
    chunk.points_in_keyframe.col(i) = (v.xyz_sum / v.count).cast<float>();
    if (with_rgb) chunk.rgb.col(i) = (v.rgb_sum / v.count).array().round().cast<std::uint8_t>();
  }
  return chunk;
}

}  // namespace cmap::map
