#include "map/voxel_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <unordered_map>

#include "map/internal/grid_index.h"

namespace cmap::map {
namespace {

struct RobotCount {
  RobotId robot = -1;  // -1: a free slot
  std::int32_t count = 0;
};

// One voxel: the sum and count of its points and how many each robot gave.
// Three robots fit inline (a voxel is rarely seen by more); more spill over.
struct Voxel {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::int32_t count = 0;
  std::array<RobotCount, 3> robots;
  std::unique_ptr<std::vector<RobotCount>> more_robots;

  RobotCount& SlotOf(RobotId robot) {
    for (auto& slot : robots)
      if (slot.robot == robot) return slot;
    if (more_robots)
      for (auto& slot : *more_robots)
        if (slot.robot == robot) return slot;
    for (auto& slot : robots)
      if (slot.robot < 0) return slot = {robot, 0};
    if (!more_robots) more_robots = std::make_unique<std::vector<RobotCount>>();
    return more_robots->emplace_back(RobotCount{robot, 0});
  }

  // sign +1 adds a point of `robot`, -1 takes it out again.
  void Add(const Eigen::Vector3d& p, RobotId robot, int sign) {
    sum += sign * p;
    count += sign;
    RobotCount& slot = SlotOf(robot);
    slot.count += sign;
    if (slot.count == 0) slot.robot = -1;
  }

  RobotId Majority() const {
    RobotCount best;
    const auto consider = [&best](const RobotCount& c) {
      if (c.robot < 0) return;
      if (c.count > best.count || (c.count == best.count && c.robot < best.robot)) best = c;
    };
    for (const auto& c : robots) consider(c);
    if (more_robots)
      for (const auto& c : *more_robots) consider(c);
    return best.robot;
  }
};

struct StoredChunk {
  MapChunk chunk;
  Pose3 T_world_keyframe;
  // The voxel each point went into at T_world_keyframe. Nodes of an
  // unordered_map do not move on rehash, and a voxel a point is in has a
  // count >= 1, so it is never purged while this points at it.
  std::vector<Voxel*> voxel_of_point;
};

bool MovedBeyond(const Pose3& from, const Pose3& to, const VoxelMapOptions& options) {
  return TranslationDistance(from, to) > options.replace_translation_m ||
         RotationAngle(from, to) > options.replace_rotation_rad;
}

}  // namespace

struct VoxelMap::Grid {
  // Voxels whose count fell to 0 stay (no free and allocate again when a
  // chunk moves away and back); Purge drops them once they are many.
  std::unordered_map<std::uint64_t, Voxel, internal::GridHash> voxels;
  std::map<Key, StoredChunk> chunks;
  std::int64_t points = 0;
  int occupied = 0;  // voxels with count >= 1
  double inverse_voxel_size = 10.0;

  // Puts the points of `c` into the voxels of its pose, remembering which.
  void Add(StoredChunk& c) {
    const Eigen::Matrix3d R = c.T_world_keyframe.R();
    const Eigen::Vector3d& t = c.T_world_keyframe.translation;
    const Eigen::Matrix3Xf& in_keyframe = c.chunk.points_in_keyframe;
    c.voxel_of_point.resize(static_cast<size_t>(in_keyframe.cols()));
    for (Eigen::Index i = 0; i < in_keyframe.cols(); ++i) {
      const Eigen::Vector3d p = R * in_keyframe.col(i).cast<double>() + t;
      Voxel& v = voxels[internal::PackVoxel(internal::VoxelOf(p, inverse_voxel_size))];
      if (v.count == 0) ++occupied;
      v.Add(p, c.chunk.robot, +1);
      c.voxel_of_point[static_cast<size_t>(i)] = &v;
    }
    points += in_keyframe.cols();
  }

  // Re-places `c` at T_new: a point whose voxel does not change only moves
  // that voxel's sum (no hashing, the common case for a small correction);
  // the others are taken out of their voxel and added to the new one.
  void Move(StoredChunk& c, const Pose3& T_new) {
    const Eigen::Matrix3d R_old = c.T_world_keyframe.R(), R_new = T_new.R();
    const Eigen::Vector3d t_old = c.T_world_keyframe.translation, t_new = T_new.translation;
    const Eigen::Matrix3Xf& in_keyframe = c.chunk.points_in_keyframe;
    for (Eigen::Index i = 0; i < in_keyframe.cols(); ++i) {
      const Eigen::Vector3d q = in_keyframe.col(i).cast<double>();
      const Eigen::Vector3d p_old = R_old * q + t_old, p_new = R_new * q + t_new;
      const Eigen::Vector3i old_voxel = internal::VoxelOf(p_old, inverse_voxel_size);
      const Eigen::Vector3i new_voxel = internal::VoxelOf(p_new, inverse_voxel_size);
      Voxel*& slot = c.voxel_of_point[static_cast<size_t>(i)];
      if (old_voxel == new_voxel) {
        slot->sum += p_new - p_old;
        continue;
      }
      slot->Add(p_old, c.chunk.robot, -1);
      if (slot->count == 0) {
        slot->sum.setZero();  // exactly empty, not a rounding residue
        --occupied;
      }
      Voxel& v = voxels[internal::PackVoxel(new_voxel)];
      if (v.count == 0) ++occupied;
      v.Add(p_new, c.chunk.robot, +1);
      slot = &v;
    }
    c.T_world_keyframe = T_new;
  }

  void PurgeEmptyVoxels() {
    if (voxels.size() < 2 * static_cast<size_t>(occupied) + 4096) return;
    std::erase_if(voxels, [](const auto& entry) { return entry.second.count == 0; });
  }
};

bool VoxelMapOptions::IsValid(std::string* why) const {
  std::string message;
  if (!(voxel_size_m >= 0.01 && voxel_size_m <= 100.0))
    message = "voxel_map.voxel_size_m must be in [0.01, 100]";
  else if (!(replace_translation_m >= 0.0))
    message = "voxel_map.replace_translation_m must be >= 0";
  else if (!(replace_rotation_rad >= 0.0))
    message = "voxel_map.replace_rotation_rad must be >= 0";
  else if (!limits.IsValid(&message))
    message = "voxel_map." + message;
  if (why) *why = message;
  return message.empty();
}

StatusOr<VoxelMap> VoxelMap::Create(const VoxelMapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  return VoxelMap(options);
}

VoxelMap::VoxelMap(const VoxelMapOptions& options)
    : options_(options), grid_(std::make_unique<Grid>()) {
  grid_->inverse_voxel_size = 1.0 / options.voxel_size_m;
}
VoxelMap::VoxelMap(VoxelMap&&) noexcept = default;
VoxelMap& VoxelMap::operator=(VoxelMap&&) noexcept = default;
VoxelMap::~VoxelMap() = default;

Status VoxelMap::AddChunk(MapChunk chunk, const Pose3& T_world_keyframe) {
  MapRejection reason;
  if (Status s = ValidateMapChunk(chunk, options_.limits, &reason); !s.ok()) {
    rejections_.Add(reason);
    return s;
  }
  if (grid_->chunks.contains(chunk.keyframe)) {
    rejections_.Add(MapRejection::kDuplicateChunk);
    return InvalidArgument(fmt::format("{}: chunk {} is already in the map",
                                       MapRejectionName(MapRejection::kDuplicateChunk),
                                       KeyToString(chunk.keyframe)));
  }
  if (Status s =
          ValidatePose(T_world_keyframe, "T_world_keyframe of " + KeyToString(chunk.keyframe));
      !s.ok()) {
    rejections_.Add(MapRejection::kInvalidPose);
    return s;
  }
  const Key key = chunk.keyframe;
  auto [it, inserted] =
      grid_->chunks.emplace(key, StoredChunk{std::move(chunk), T_world_keyframe, {}});
  grid_->Add(it->second);
  return Status::Ok();
}

StatusOr<PoseUpdateSummary> VoxelMap::UpdatePoses(const std::map<Key, Pose3>& T_world_keyframes) {
  // Step 1: every pose valid, or nothing moves.
  Status first_error;
  for (const auto& [key, T] : T_world_keyframes) {
    if (Status s = ValidatePose(T, "T_world_keyframe of " + KeyToString(key)); !s.ok()) {
      rejections_.Add(MapRejection::kInvalidPose);
      if (first_error.ok()) first_error = s;
    }
  }
  if (!first_error.ok()) return first_error;
  // Step 2: re-place the chunks that moved beyond the thresholds.
  PoseUpdateSummary summary;
  for (const auto& [key, T] : T_world_keyframes) {
    auto it = grid_->chunks.find(key);
    if (it == grid_->chunks.end()) {
      rejections_.Add(MapRejection::kUnknownKeyframe);
      ++summary.unknown;
      continue;
    }
    if (!MovedBeyond(it->second.T_world_keyframe, T, options_)) {
      ++summary.unchanged;
      continue;
    }
    grid_->Move(it->second, T);
    ++summary.moved;
  }
  grid_->PurgeEmptyVoxels();
  return summary;
}

int VoxelMap::num_voxels() const { return grid_->occupied; }
int VoxelMap::num_chunks() const { return static_cast<int>(grid_->chunks.size()); }
std::int64_t VoxelMap::num_points() const { return grid_->points; }

VoxelCloud VoxelMap::Cloud() const {
  std::vector<std::pair<std::uint64_t, const Voxel*>> occupied;
  occupied.reserve(static_cast<size_t>(grid_->occupied));
  for (const auto& [key, voxel] : grid_->voxels)
    if (voxel.count > 0) occupied.emplace_back(key, &voxel);
  std::sort(occupied.begin(), occupied.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  VoxelCloud cloud;
  cloud.points_in_world.resize(3, static_cast<Eigen::Index>(occupied.size()));
  cloud.majority_robot.reserve(occupied.size());
  cloud.point_count.reserve(occupied.size());
  for (size_t i = 0; i < occupied.size(); ++i) {
    const Voxel& v = *occupied[i].second;
    cloud.points_in_world.col(static_cast<Eigen::Index>(i)) = (v.sum / v.count).cast<float>();
    cloud.majority_robot.push_back(v.Majority());
    cloud.point_count.push_back(v.count);
  }
  return cloud;
}

std::vector<PlacedChunk> VoxelMap::PlacedChunks() const {
  std::vector<PlacedChunk> placed;
  placed.reserve(grid_->chunks.size());
  for (const auto& [key, stored] : grid_->chunks) {
    placed.push_back({&stored.chunk, stored.T_world_keyframe, Eigen::Vector3d::Zero(), {}});
  }
  return placed;
}

std::optional<Pose3> VoxelMap::ChunkPose(Key keyframe) const {
  auto it = grid_->chunks.find(keyframe);
  if (it == grid_->chunks.end()) return std::nullopt;
  return it->second.T_world_keyframe;
}

}  // namespace cmap::map
