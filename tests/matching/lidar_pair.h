// The fast_gicp outdoor lidar pair of ../shared/data, loaded once per test binary.
#pragma once

#include <gtest/gtest.h>

#include "matching/scan_io.h"
#include "test_paths.h"

namespace cmap::matching::testing {

struct LidarPair {
  PointCloud source;      // 251371071.pcd
  PointCloud target;      // 251370668.pcd
  Pose3 T_target_source;  // small_gicp's published T_target_source
};

inline StatusOr<Pose3> ReadMatrix4(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open " + path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> m(i / 4, i % 4))) return InvalidArgument(path + ": expected 16 numbers");
  }
  return Pose3::FromMatrix(m).Normalized();
}

// Null (after a test failure naming the file) when the data cannot be read.
inline const LidarPair* GetLidarPair() {
  static const LidarPair* pair = []() -> const LidarPair* {
    const auto dir = cmap::testing::SharedData("pointclouds_lidar_gicp");
    const StatusOr<PointCloud> source = ReadPointCloud((dir / "fast_gicp/251371071.pcd").string());
    const StatusOr<PointCloud> target = ReadPointCloud((dir / "fast_gicp/251370668.pcd").string());
    const StatusOr<Pose3> reference =
        ReadMatrix4((dir / "small_gicp/T_target_source.txt").string());
    if (!source.ok() || !target.ok() || !reference.ok()) return nullptr;
    return new LidarPair{*source, *target, *reference};
  }();
  if (pair == nullptr)
    ADD_FAILURE() << "cannot read the lidar pair under " << cmap::testing::SharedData();
  return pair;
}

}  // namespace cmap::matching::testing
