// VoxelMap: the team's global point cloud, of bounded resolution (issue 13).
//
// Every chunk (map_chunk.h) is placed at the newest pose of its keyframe,
// T_world_keyframe, and its points are summed into a hash grid of
// voxel_size_m cells aligned with the world frame. Each voxel keeps the sum
// of its points, their count and the count per robot, so its centroid and
// majority robot are exact and a chunk can be taken out again: re-placing a
// chunk moves each of its points, which touches only that chunk's points
// (incremental); a point that stays in its voxel (most, for a correction
// below the voxel size) only shifts that voxel's sum, the others leave their
// voxel and join the new one. When the chunks moved hold at least half the
// map's points and their median move is a voxel or more (a round that moved
// the whole map), nearly every point changes voxel anyway, and UpdatePoses
// instead bins every point anew, radix-sorted by voxel (the same voxels,
// counts and robots, centroids rounded through float: micrometres), which
// writes the voxels in order instead of finding each at random. Only chunks
// whose keyframe moved by more than the thresholds are re-placed; the pose a
// chunk is placed at is the reference for the next comparison, so skipped
// small moves never accumulate beyond a threshold.
//
// Memory: the voxels grow with the area (and height range) covered, not with
// the number of robots or the time spent: re-observing ground adds counts, not
// voxels. The chunks themselves (needed to re-place them) are kept and grow
// with the number of keyframes, with 4 bytes per point that find its voxel
// again; voxels emptied by a move are dropped once they outnumber the
// occupied ones. Binning the whole map anew needs 48 bytes a point for the
// duration of the call (1.7 GB for the 35 M points of lunar_team at 0.1 m).
//
// Every input from another robot is validated (ValidateMapChunk, unit
// quaternions); a refused call is counted by reason in rejections() and leaves
// the map unchanged. Not thread-safe: one writer; const members may run
// concurrently with each other.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "map/map_chunk.h"

namespace cmap::map {

struct VoxelMapOptions {
  double voxel_size_m = 0.1;  // world-aligned grid of the global cloud
  // A chunk is re-placed when its keyframe moved by more than either
  // threshold since it was last placed. 0.002 rad moves a point 20 m away by 4 cm.
  double replace_translation_m = 0.02;
  double replace_rotation_rad = 0.002;
  MapChunkLimits limits;  // what AddChunk accepts

  bool IsValid(std::string* why) const;
};

// The cloud of voxel centroids in the world frame, sorted by voxel (a fixed
// order: equal maps give equal clouds).
struct VoxelCloud {
  Eigen::Matrix3Xf points_in_world;     // centroid of each voxel's points, metres
  std::vector<RobotId> majority_robot;  // the robot with most points in it (lowest id on a tie)
  std::vector<int> point_count;         // points summed into it
  int size() const { return static_cast<int>(points_in_world.cols()); }
};

struct PoseUpdateSummary {
  int moved = 0;      // chunks re-placed
  int unchanged = 0;  // known chunks whose keyframe moved less than the thresholds
  int unknown = 0;    // poses for keyframes without a chunk (counted as kUnknownKeyframe)
};

class VoxelMap {
 public:
  // Fails with INVALID_ARGUMENT naming the field when options are invalid.
  static StatusOr<VoxelMap> Create(const VoxelMapOptions& options);

  VoxelMap(VoxelMap&&) noexcept;
  VoxelMap& operator=(VoxelMap&&) noexcept;
  ~VoxelMap();

  // Takes `chunk` (moved in, owned by the map) and places it at
  // T_world_keyframe. Refused, counted and without effect when the chunk fails
  // ValidateMapChunk (its reason), when a chunk for its keyframe is already
  // held (kDuplicateChunk), or when the pose is invalid (kInvalidPose).
  // Errors are INVALID_ARGUMENT whose message starts with the reason's name.
  Status AddChunk(MapChunk chunk, const Pose3& T_world_keyframe);

  // Re-places every held chunk whose keyframe in `T_world_keyframes` moved
  // beyond the thresholds. Poses for keyframes without a chunk are skipped and
  // counted (kUnknownKeyframe). All or nothing for bad poses: when any pose is
  // invalid, each one is counted (kInvalidPose), INVALID_ARGUMENT is returned
  // and nothing moves.
  StatusOr<PoseUpdateSummary> UpdatePoses(const std::map<Key, Pose3>& T_world_keyframes);

  int num_voxels() const;
  int num_chunks() const;
  std::int64_t num_points() const;  // points summed over all voxels
  // The voxel centroids (see VoxelCloud). O(voxels log voxels).
  VoxelCloud Cloud() const;
  // Every held chunk at the pose it is placed at, by Key. The pointers stay
  // valid until the map is destroyed or moved from (chunks are never removed).
  std::vector<PlacedChunk> PlacedChunks() const;
  // The pose the chunk of `keyframe` is placed at; nullopt when none is held.
  std::optional<Pose3> ChunkPose(Key keyframe) const;
  const RejectionCounts& rejections() const { return rejections_; }
  const VoxelMapOptions& options() const { return options_; }

 private:
  struct Grid;
  explicit VoxelMap(const VoxelMapOptions& options);

  VoxelMapOptions options_;
  std::unique_ptr<Grid> grid_;  // the voxels and the chunks placed in them
  RejectionCounts rejections_;
};

}  // namespace cmap::map
