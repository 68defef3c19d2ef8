// Integer grid indices packed into one 64-bit hash-map key (internal to
// src/map; not included by other modules).
//
// A voxel index is floor(p / size) per axis, packed as three 21-bit two's-
// complement fields: +-1,048,575 voxels per axis, +-104 km at 0.1 m. A cell
// index (2-D) packs two 32-bit fields. Callers keep coordinates within that
// range (ValidateMapChunk's max_point_range_m and the pose checks do).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace cmap::map::internal {

inline constexpr std::int64_t kVoxelAxisLimit = (std::int64_t{1} << 20) - 1;

inline std::uint64_t PackVoxel(const Eigen::Vector3i& v) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  return ((static_cast<std::uint64_t>(v.x()) & kMask) << 42) |
         ((static_cast<std::uint64_t>(v.y()) & kMask) << 21) |
         (static_cast<std::uint64_t>(v.z()) & kMask);
}

inline Eigen::Vector3i UnpackVoxel(std::uint64_t key) {
  const auto field = [key](int shift) {
    const std::int64_t raw = static_cast<std::int64_t>((key >> shift) & ((1u << 21) - 1));
    return static_cast<int>(raw >= (1 << 20) ? raw - (1 << 21) : raw);
  };
  return {field(42), field(21), field(0)};
}

inline Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p, double inverse_size) {
  return {static_cast<int>(std::floor(p.x() * inverse_size)),
          static_cast<int>(std::floor(p.y() * inverse_size)),
          static_cast<int>(std::floor(p.z() * inverse_size))};
}

inline std::uint64_t PackCell(int ix, int iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
         static_cast<std::uint32_t>(iy);
}
inline int CellX(std::uint64_t key) {
  return static_cast<int>(static_cast<std::uint32_t>(key >> 32));
}
inline int CellY(std::uint64_t key) { return static_cast<int>(static_cast<std::uint32_t>(key)); }

// splitmix64's finaliser: packed keys differ in few bits, std::hash is identity.
struct GridHash {
  std::size_t operator()(std::uint64_t x) const {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return static_cast<std::size_t>(x);
  }
};

}  // namespace cmap::map::internal
