// How VoxelMap finds and packs voxels (internal to src/map; not included by
// other modules): KeyTable, an open-addressing map of packed keys; VoxelIndex,
// voxel -> index into the map's dense voxel array through 8^3 blocks; and
// CompactPacking, voxels packed in as few bits as a map's extent needs, for
// radix-sorting the points of a whole map by voxel (BinnedPoint).
//
// Not thread-safe: VoxelIndex::Find caches the last block, so even lookups
// write. Coordinates are within grid_index.h's range.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "map/internal/grid_index.h"

namespace cmap::map::internal {

// Packed key -> index: open addressing with linear probing over a
// power-of-two table at most half full. Keys are never erased one by one
// (Clear empties it), so probing needs no tombstones.
class KeyTable {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;

  // The index stored for `key`, or kNone.
  std::uint32_t Find(std::uint64_t key) const {
    if (slots_.empty()) return kNone;
    for (std::size_t s = Home(key);; s = (s + 1) & mask_) {
      if (slots_[s].index == kNone) return kNone;
      if (slots_[s].key == key) return slots_[s].index;
    }
  }
  // Stores key -> index; the key must not be present.
  void Insert(std::uint64_t key, std::uint32_t index) {
    if (2 * (size_ + 1) > slots_.size()) Grow();
    Place(key, index);
  }
  void Clear() {
    slots_.clear();
    mask_ = 0;
    size_ = 0;
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t index = kNone;
  };
  std::size_t Home(std::uint64_t key) const { return internal::GridHash{}(key) & mask_; }
  void Place(std::uint64_t key, std::uint32_t index) {
    std::size_t s = Home(key);
    while (slots_[s].index != kNone) s = (s + 1) & mask_;
    slots_[s] = {key, index};
    ++size_;
  }
  void Grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<std::size_t>(1024, 2 * old.size()), Slot{});
    mask_ = slots_.size() - 1;
    size_ = 0;
    for (const Slot& slot : old)
      if (slot.index != kNone) Place(slot.key, slot.index);
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

// Voxel -> index into the dense voxel array, in two levels: blocks of
// 8 x 8 x 8 voxels found by a KeyTable, each an array of indices. A chunk's
// points come sorted by voxel in its keyframe frame (BuildMapChunk), so
// consecutive points mostly share a block and the last block found answers
// without hashing: re-placing a map touched a large, randomly hashed table
// once per point. 2 KiB a block; a surface fills about 64 voxels of a block's
// 512, so about 32 bytes a voxel, as the half-full table of voxels was.
class VoxelIndex {
 public:
  static constexpr std::uint32_t kNone = KeyTable::kNone;

  // The index stored for voxel `v`, or kNone.
  std::uint32_t Find(const Eigen::Vector3i& v) {
    const Block* block = BlockOf(v, false);
    return block ? (*block)[InBlock(v)] : kNone;
  }
  // Stores v -> index; v must not be present.
  void Insert(const Eigen::Vector3i& v, std::uint32_t index) { (*BlockOf(v, true))[InBlock(v)] = index; }
  void Clear() {
    table_.Clear();
    blocks_.clear();
    last_ = nullptr;
  }

 private:
  static constexpr int kShift = 3, kSide = 1 << kShift;
  using Block = std::array<std::uint32_t, kSide * kSide * kSide>;

  static std::size_t InBlock(const Eigen::Vector3i& v) {
    constexpr int m = kSide - 1;
    return static_cast<std::size_t>(((v.x() & m) << (2 * kShift)) | ((v.y() & m) << kShift) |
                                    (v.z() & m));
  }
  // The block holding v (created filled with kNone when `create`), or null.
  Block* BlockOf(const Eigen::Vector3i& v, bool create) {
    const std::uint64_t key = internal::PackVoxel(
        Eigen::Vector3i(v.x() >> kShift, v.y() >> kShift, v.z() >> kShift));
    if (last_ && key == last_key_) return last_;
    std::uint32_t b = table_.Find(key);
    if (b == kNone) {
      if (!create) return nullptr;
      b = static_cast<std::uint32_t>(blocks_.size());
      blocks_.push_back(std::make_unique<Block>());
      blocks_.back()->fill(kNone);
      table_.Insert(key, b);
    }
    last_key_ = key;
    last_ = blocks_[b].get();
    return last_;
  }

  KeyTable table_;  // block key -> index into blocks_
  std::vector<std::unique_ptr<Block>> blocks_;
  std::uint64_t last_key_ = 0;
  Block* last_ = nullptr;  // the block of last_key_; null: none cached
};

// One point binned by RebuildAll: its voxel's compact key (then its robot's
// ordinal in the low bits), its world position and its number in the map.
struct BinnedPoint {
  std::uint64_t key = 0;
  Eigen::Vector3f p_world = Eigen::Vector3f::Zero();
  std::uint32_t point = 0;
};

inline int BitsFor(std::int64_t values) {  // bits to hold 0 .. values - 1
  int bits = 0;
  while ((std::int64_t{1} << bits) < values) ++bits;
  return bits;
}

// Voxels packed relative to the lowest one, in as few bits as the map's extent
// needs (x highest), so that a radix sort over them takes few passes.
struct CompactPacking {
  Eigen::Vector3i lo = Eigen::Vector3i::Zero();
  Eigen::Vector3i bits = Eigen::Vector3i::Zero();
  int robot_bits = 0;

  int total_bits() const { return bits.sum() + robot_bits; }
  std::uint64_t Pack(const Eigen::Vector3i& v, int robot) const {
    const Eigen::Vector3i d = v - lo;
    return ((((std::uint64_t(d.x()) << bits.y()) | std::uint64_t(d.y())) << bits.z() |
             std::uint64_t(d.z()))
            << robot_bits) |
           std::uint64_t(robot);
  }
  Eigen::Vector3i Voxel(std::uint64_t key) const {  // of a Pack()ed key
    key >>= robot_bits;
    const auto field = [&key](int b) {
      const int f = static_cast<int>(key & ((std::uint64_t{1} << b) - 1));
      key >>= b;
      return f;
    };
    const int z = field(bits.z()), y = field(bits.y()), x = field(bits.x());
    return lo + Eigen::Vector3i(x, y, z);
  }
};

}  // namespace cmap::map::internal
