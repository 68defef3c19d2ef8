// Map chunks: one keyframe's share of the team map (issue 13).
//
// A robot merges the scans around a keyframe into that keyframe's own body
// frame and voxel-downsamples them once. The points never change afterwards:
// when the team's estimate moves the keyframe, only its pose moves, so a
// chunk is sent once and re-placed any number of times (voxel_map.h,
// elevation_map.h).
//
// Also here: why a chunk (or a pose for one) is refused, as a named,
// countable reason shared by every map of this module.
//
// Pure functions and value types; thread-safe (no shared state).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/dataset.h"

namespace cmap::map {

// Why a map refused an input. Every map counts its refusals by reason
// (RejectionCounts) and is unchanged by a refused call.
enum class MapRejection {
  kEmpty,                // a chunk without points
  kNonFinitePoint,       // a NaN or infinite coordinate
  kPointTooFar,          // a point further than limits.max_point_range_m from the keyframe
  kVoxelSizeOutOfRange,  // voxel_size_m outside [min_voxel_size_m, max_voxel_size_m]
  kTooManyPoints,        // more than limits.max_points
  kRgbSizeMismatch,      // rgb given, but not one column per point
  kRobotKeyMismatch,     // the keyframe Key names another robot than `robot`
  kDuplicateChunk,       // a chunk for this keyframe is already in the map
  kInvalidPose,          // a non-finite pose or a non-unit quaternion
  kUnknownKeyframe,      // a pose for a keyframe of which the map holds no chunk
};
inline constexpr int kNumMapRejections = 10;

// "empty", "non_finite_point", ...: the spelling used in messages and counters.
const char* MapRejectionName(MapRejection reason);

// Refusals counted by reason. Not thread-safe to modify.
class RejectionCounts {
 public:
  void Add(MapRejection reason) { ++counts_[static_cast<int>(reason)]; }
  std::int64_t operator[](MapRejection reason) const { return counts_[static_cast<int>(reason)]; }
  std::int64_t total() const;

 private:
  std::array<std::int64_t, kNumMapRejections> counts_{};
};

// One keyframe's points, in that keyframe's body frame (x forward, y left,
// z up, metres). Identified by `keyframe`; the robot is stored for colouring
// and must agree with KeyRobot(keyframe) when the key names a robot.
struct MapChunk {
  RobotId robot = 0;
  Key keyframe = 0;
  double stamp_s = 0.0;       // the keyframe's stamp
  double voxel_size_m = 0.1;  // the grid the points were downsampled on
  Eigen::Matrix3Xf points_in_keyframe;
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;  // empty, or one column per point

  bool has_rgb() const { return rgb.cols() > 0; }
  int size() const { return static_cast<int>(points_in_keyframe.cols()); }
};

// What a receiver accepts. Bounds keep a corrupt or hostile chunk from
// costing unbounded memory or time.
struct MapChunkLimits {
  double min_voxel_size_m = 0.01;
  double max_voxel_size_m = 2.0;
  int max_points = 100000;
  double max_point_range_m = 500.0;  // from the keyframe origin

  bool IsValid(std::string* why) const;
};

// OK, or INVALID_ARGUMENT whose message starts with the reason's name
// ("non_finite_point: chunk b17 point 3 is (nan, 0, 1)"). When not OK and
// `reason` is not null, *reason is set. Checks in the order of MapRejection:
// empty, non-finite, too far, voxel size, too many points, rgb size, robot key.
Status ValidateMapChunk(const MapChunk& chunk, const MapChunkLimits& limits,
                        MapRejection* reason = nullptr);

// OK or INVALID_ARGUMENT "invalid_pose: <what>" for a pose with a non-finite
// coefficient or a quaternion further than 1e-6 from unit norm.
Status ValidatePose(const Pose3& T, const std::string& what);

// How uncertain a keyframe's pose is in the directions that move heights:
// the variance of its height and of its tilt (roll and pitch, treated as
// isotropic), as the team's estimate gives them. Used by elevation_map.h.
struct PoseUncertainty {
  double height_variance_m2 = 0.0;
  double tilt_variance_rad2 = 0.0;
};

// A chunk at a pose in the world frame (ENU in a team), borrowed: `chunk`
// must outlive every use of the PlacedChunk. The sensor origin, from which
// ranges are measured, is the keyframe origin unless given.
struct PlacedChunk {
  const MapChunk* chunk = nullptr;
  Pose3 T_world_keyframe;
  Eigen::Vector3d sensor_in_keyframe = Eigen::Vector3d::Zero();
  std::optional<PoseUncertainty> pose_uncertainty;
};

struct MapChunkOptions {
  double voxel_size_m = 0.1;  // the chunk's downsampling grid, in the keyframe frame
  double min_range_m = 0.5;   // from the scan origin: drops returns from the robot's own body
  double max_range_m = 40.0;  // from the scan origin: far returns are sparse and noisy

  bool IsValid(std::string* why) const;
};

// One scan to merge: its points in the scan's frame (the body or the sensor
// frame, whichever the points are in) and the pose of that frame in the
// keyframe's body frame. The scan is borrowed for the call, not owned.
struct ScanInKeyframe {
  const ScanCloud* scan = nullptr;
  Pose3 T_keyframe_scan;
};

// Merges `scans` into the keyframe frame and voxel-downsamples them
// (Step 1: range-filter each scan about its own origin and move it into the
// keyframe frame; Step 2: one centroid (and mean colour) per occupied voxel
// of a hash grid of voxel_size_m aligned with the keyframe frame). rgb is
// kept only when every scan has colour. Points come out sorted by voxel, so
// equal inputs give bit-identical chunks.
// Fails (INVALID_ARGUMENT) on invalid options, a null scan, an invalid
// T_keyframe_scan, a scan whose rgb is not one column per point, or when no
// finite point within range is left ("empty: ..."). Non-finite points
// are dropped, not errors: a lidar reports no-return as NaN.
StatusOr<MapChunk> BuildMapChunk(RobotId robot, Key keyframe, double stamp_s,
                                 std::span<const ScanInKeyframe> scans,
                                 const MapChunkOptions& options);

}  // namespace cmap::map
