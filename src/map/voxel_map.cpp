#include "map/voxel_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <utility>

#include "map/internal/grid_index.h"
#include "map/internal/radix_sort.h"
#include "map/internal/voxel_index.h"

namespace cmap::map {
namespace {

struct RobotCount {
  RobotId robot = -1;  // -1: a free slot
  std::int32_t count = 0;
};

// One voxel: the sum and count of its points and how many each robot gave.
// Three robots fit inline (a voxel is rarely seen by more); more spill over.
// One cache line each: re-placing a map reads voxels at random.
struct alignas(64) Voxel {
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
  // The index (into Grid::voxels) of the voxel each point went into at
  // T_world_keyframe. A voxel a point is in has a count >= 1, so it is
  // never purged while this names it; Purge renumbers these.
  std::vector<std::uint32_t> voxel_of_point;
};

// The median distance from each chunk's pose to its new one (0 for none).
template <typename Moves>
double MedianTranslation(const Moves& moves) {
  std::vector<double> d;
  for (const auto& [stored, T] : moves) d.push_back(TranslationDistance(stored->T_world_keyframe, T));
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

bool MovedBeyond(const Pose3& from, const Pose3& to, const VoxelMapOptions& options) {
  return TranslationDistance(from, to) > options.replace_translation_m ||
         RotationAngle(from, to) > options.replace_rotation_rad;
}

}  // namespace

using internal::BinnedPoint;
using internal::BitsFor;
using internal::CompactPacking;
using internal::VoxelIndex;

struct VoxelMap::Grid {
  static constexpr Eigen::Index kPrefetchAhead = 8;
  // Voxels whose count fell to 0 stay (no free and allocate again when a
  // chunk moves away and back); Purge drops them once they are many.
  std::vector<Voxel> voxels;
  std::vector<std::uint64_t> voxel_keys;  // the packed key of each voxel
  VoxelIndex index;
  std::map<Key, StoredChunk> chunks;
  std::int64_t points = 0;
  int occupied = 0;  // voxels with count >= 1
  double inverse_voxel_size = 10.0;
  // RebuildAll's buffers, kept between calls (cleared, not freed): they are
  // tens of bytes a point, above the heap's mmap threshold, so fresh ones
  // cost a page fault per 4 kB (BENCHMARKS, "Re-placing again"). The price
  // is that memory held while the map lives.
  std::vector<BinnedPoint> rebuild_binned, rebuild_scratch;
  std::vector<std::uint32_t> rebuild_voxel_of;

  // The voxel `v`, created empty when there is none.
  std::uint32_t VoxelAt(const Eigen::Vector3i& v) {
    std::uint32_t i = index.Find(v);
    if (i != VoxelIndex::kNone) return i;
    i = static_cast<std::uint32_t>(voxels.size());
    voxels.emplace_back();
    voxel_keys.push_back(internal::PackVoxel(v));
    index.Insert(v, i);
    return i;
  }

  void AddPoint(const Eigen::Vector3d& p, RobotId robot, std::uint32_t* slot) {
    *slot = VoxelAt(internal::VoxelOf(p, inverse_voxel_size));
    Voxel& v = voxels[*slot];
    if (v.count == 0) ++occupied;
    v.Add(p, robot, +1);
  }

  // Puts the points of `c` into the voxels of its pose, remembering which.
  void Add(StoredChunk& c) {
    const Eigen::Matrix3d R = c.T_world_keyframe.R();
    const Eigen::Vector3d& t = c.T_world_keyframe.translation;
    const Eigen::Matrix3Xf& in_keyframe = c.chunk.points_in_keyframe;
    c.voxel_of_point.resize(static_cast<size_t>(in_keyframe.cols()));
    for (Eigen::Index i = 0; i < in_keyframe.cols(); ++i) {
      AddPoint(R * in_keyframe.col(i).cast<double>() + t, c.chunk.robot,
               &c.voxel_of_point[static_cast<size_t>(i)]);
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
    const auto n = static_cast<Eigen::Index>(c.voxel_of_point.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      // The voxel a later point leaves, fetched ahead: a miss each otherwise.
      if (i + kPrefetchAhead < n)
        __builtin_prefetch(&voxels[c.voxel_of_point[static_cast<size_t>(i + kPrefetchAhead)]], 1);
      const Eigen::Vector3d q = in_keyframe.col(i).cast<double>();
      const Eigen::Vector3d p_old = R_old * q + t_old, p_new = R_new * q + t_new;
      const Eigen::Vector3i old_voxel = internal::VoxelOf(p_old, inverse_voxel_size);
      const Eigen::Vector3i new_voxel = internal::VoxelOf(p_new, inverse_voxel_size);
      std::uint32_t& slot = c.voxel_of_point[static_cast<size_t>(i)];
      if (old_voxel == new_voxel) {
        voxels[slot].sum += p_new - p_old;
        continue;
      }
      Voxel& old = voxels[slot];
      old.Add(p_old, c.chunk.robot, -1);
      if (old.count == 0) {
        old.sum.setZero();  // exactly empty, not a rounding residue
        --occupied;
      }
      AddPoint(p_new, c.chunk.robot, &slot);
    }
    c.T_world_keyframe = T_new;
  }

  // Calls f(chunk, i, p_world, voxel) for every point of every chunk at its pose.
  template <typename F>
  void ForEachPoint(F&& f) const {
    for (const auto& [key, c] : chunks) {
      const Eigen::Matrix3d R = c.T_world_keyframe.R();
      const Eigen::Vector3d& t = c.T_world_keyframe.translation;
      const Eigen::Matrix3Xf& in_keyframe = c.chunk.points_in_keyframe;
      for (Eigen::Index i = 0; i < in_keyframe.cols(); ++i) {
        const Eigen::Vector3d p = R * in_keyframe.col(i).cast<double>() + t;
        f(c, i, p, internal::VoxelOf(p, inverse_voxel_size));
      }
    }
  }

  // RebuildAll's step 1: the packing of the chunks' voxels and robots;
  // nullopt when it needs more than 64 bits or the map holds no point.
  std::optional<CompactPacking> Packing(std::map<RobotId, int>* robot_ordinal) const {
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
    ForEachPoint([&](const StoredChunk&, Eigen::Index, const Eigen::Vector3d&,
                     const Eigen::Vector3i& v) { lo = lo.cwiseMin(v), hi = hi.cwiseMax(v); });
    if (points == 0 || (lo.array() > hi.array()).any()) return std::nullopt;
    for (const auto& [key, c] : chunks) robot_ordinal->emplace(c.chunk.robot, 0);
    int next = 0;
    for (auto& [robot, ordinal] : *robot_ordinal) ordinal = next++;
    CompactPacking packing;
    packing.lo = lo;
    for (int a = 0; a < 3; ++a) packing.bits[a] = BitsFor(std::int64_t{hi[a]} - lo[a] + 1);
    packing.robot_bits = BitsFor(next);
    if (packing.total_bits() > 64) return std::nullopt;
    return packing;
  }

  // RebuildAll's step 3: one voxel per run of equal voxel keys in the sorted
  // points, its robots' counts from the runs of equal robots within it; the
  // number of each point's voxel into voxel_of (by the point's number).
  void VoxelsFromSorted(const std::vector<BinnedPoint>& sorted, const CompactPacking& packing,
                        const std::vector<RobotId>& robot_of_ordinal,
                        std::vector<std::uint32_t>* voxel_of) {
    const std::uint64_t robot_mask = (std::uint64_t{1} << packing.robot_bits) - 1;
    for (std::size_t i = 0; i < sorted.size();) {
      const std::uint64_t voxel_key = sorted[i].key & ~robot_mask;
      const auto index = static_cast<std::uint32_t>(voxels.size());
      Voxel& v = voxels.emplace_back();
      voxel_keys.push_back(internal::PackVoxel(packing.Voxel(voxel_key)));
      for (; i < sorted.size() && (sorted[i].key & ~robot_mask) == voxel_key; ++i) {
        v.sum += sorted[i].p_world.cast<double>();
        ++v.count;
        v.SlotOf(robot_of_ordinal[sorted[i].key & robot_mask]).count += 1;
        (*voxel_of)[sorted[i].point] = index;
      }
    }
    occupied = static_cast<int>(voxels.size());
  }

  // Re-bins every chunk at its T_world_keyframe from scratch: the points
  // sorted by voxel (radix, few passes), so the voxels are written in order
  // instead of found one by one at random, which is what re-placing most of
  // a map cost. Positions are rounded to float on the way (micrometres at
  // kilometres). False, and nothing changed, when the map's extent and robots
  // do not pack into 64 bits (kilometres at 0.1 m fit).
  bool RebuildAll() {
    std::map<RobotId, int> robot_ordinal;
    const auto packing = Packing(&robot_ordinal);
    if (!packing) return false;
    std::vector<RobotId> robot_of_ordinal;
    for (const auto& [robot, ordinal] : robot_ordinal) robot_of_ordinal.push_back(robot);
    // Step 2: every point with its compact key, sorted.
    std::vector<BinnedPoint>& binned = rebuild_binned;
    binned.clear();
    binned.reserve(static_cast<std::size_t>(points));
    ForEachPoint([&](const StoredChunk& c, Eigen::Index, const Eigen::Vector3d& p,
                     const Eigen::Vector3i& v) {
      binned.push_back({packing->Pack(v, robot_ordinal.at(c.chunk.robot)), p.cast<float>(),
                        static_cast<std::uint32_t>(binned.size())});
    });
    internal::RadixSortByKey(binned, packing->total_bits(), rebuild_scratch);
    // Step 3: the voxels, then the index and each chunk's point -> voxel.
    voxels.clear();
    voxel_keys.clear();
    index.Clear();
    std::vector<std::uint32_t>& voxel_of = rebuild_voxel_of;
    voxel_of.resize(binned.size());
    VoxelsFromSorted(binned, *packing, robot_of_ordinal, &voxel_of);
    for (std::size_t i = 0; i < voxels.size(); ++i)
      index.Insert(internal::UnpackVoxel(voxel_keys[i]), static_cast<std::uint32_t>(i));
    std::size_t next = 0;
    for (auto& [key, c] : chunks) {
      std::copy_n(voxel_of.begin() + static_cast<std::ptrdiff_t>(next), c.voxel_of_point.size(),
                  c.voxel_of_point.begin());
      next += c.voxel_of_point.size();
    }
    return true;
  }

  // Drops the empty voxels once they outnumber the occupied ones, keeping
  // the others in their order, and renumbers every chunk's point indices.
  void PurgeEmptyVoxels() {
    if (voxels.size() < 2 * static_cast<size_t>(occupied) + 4096) return;
    std::vector<std::uint32_t> renumbered(voxels.size(), VoxelIndex::kNone);
    std::size_t kept = 0;
    index.Clear();
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      if (voxels[i].count == 0) continue;
      renumbered[i] = static_cast<std::uint32_t>(kept);
      if (kept != i) {
        voxels[kept] = std::move(voxels[i]);
        voxel_keys[kept] = voxel_keys[i];
      }
      index.Insert(internal::UnpackVoxel(voxel_keys[kept]), static_cast<std::uint32_t>(kept));
      ++kept;
    }
    voxels.resize(kept);
    voxel_keys.resize(kept);
    for (auto& [key, stored] : chunks)
      for (std::uint32_t& v : stored.voxel_of_point) v = renumbered[v];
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
  // Step 2: the chunks that moved beyond the thresholds.
  PoseUpdateSummary summary;
  std::vector<std::pair<StoredChunk*, Pose3>> moves;
  std::int64_t moved_points = 0;
  for (const auto& [key, T] : T_world_keyframes) {
    auto it = grid_->chunks.find(key);
    if (it == grid_->chunks.end()) {
      rejections_.Add(MapRejection::kUnknownKeyframe);
      ++summary.unknown;
    } else if (!MovedBeyond(it->second.T_world_keyframe, T, options_)) {
      ++summary.unchanged;
    } else {
      moves.emplace_back(&it->second, T);
      moved_points += it->second.chunk.size();
    }
  }
  summary.moved = static_cast<int>(moves.size());
  // Step 3: re-placed one by one or, when the moves hold most of the map's
  // points and are mostly a voxel or more (so nearly every point changes
  // voxel), all binned anew: the same voxels, found in order, not at random.
  if (2 * moved_points >= grid_->points && MedianTranslation(moves) >= options_.voxel_size_m) {
    for (auto& [stored, T] : moves) std::swap(stored->T_world_keyframe, T);
    if (grid_->RebuildAll()) return summary;
    for (auto& [stored, T] : moves) std::swap(stored->T_world_keyframe, T);  // back, to move
  }
  for (auto& [stored, T] : moves) grid_->Move(*stored, T);
  grid_->PurgeEmptyVoxels();
  return summary;
}

int VoxelMap::num_voxels() const { return grid_->occupied; }
int VoxelMap::num_chunks() const { return static_cast<int>(grid_->chunks.size()); }
std::int64_t VoxelMap::num_points() const { return grid_->points; }

VoxelCloud VoxelMap::Cloud() const {
  std::vector<std::pair<std::uint64_t, const Voxel*>> occupied;
  occupied.reserve(static_cast<size_t>(grid_->occupied));
  for (std::size_t i = 0; i < grid_->voxels.size(); ++i)
    if (grid_->voxels[i].count > 0) occupied.emplace_back(grid_->voxel_keys[i], &grid_->voxels[i]);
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
