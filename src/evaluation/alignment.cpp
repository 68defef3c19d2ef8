#include "evaluation/alignment.h"

#include <fmt/format.h>

#include <Eigen/Geometry>

namespace cmap {

const char* AlignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone:
      return "none";
    case AlignmentMode::kSE3:
      return "se3";
  }
  return "unknown";
}

StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& text) {
  if (text == "none") return AlignmentMode::kNone;
  if (text == "se3") return AlignmentMode::kSE3;
  return InvalidArgument(fmt::format("unknown alignment '{}'; expected none or se3", text));
}

StatusOr<Pose3> AlignSE3(const std::vector<Eigen::Vector3d>& p_gt,
                         const std::vector<Eigen::Vector3d>& p_est) {
  if (p_gt.size() != p_est.size()) {
    return InvalidArgument(fmt::format("alignment needs paired positions, got {} ground-truth and {} estimated",
                                       p_gt.size(), p_est.size()));
  }
  if (p_gt.size() < 2) {
    return FailedPrecondition(
        fmt::format("se3 alignment needs at least 2 matched poses, got {}", p_gt.size()));
  }
  const auto n = static_cast<Eigen::Index>(p_gt.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    src.col(k) = p_est[static_cast<std::size_t>(k)];
    dst.col(k) = p_gt[static_cast<std::size_t>(k)];
  }
  const Eigen::Matrix4d T_gtworld_estworld = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  return Pose3::FromMatrix(T_gtworld_estworld).Normalized();
}

Trajectory TransformTrajectory(const Pose3& T_gtworld_estworld, const Trajectory& trajectory) {
  Trajectory out = trajectory;
  for (auto& pose : out) pose.T_world_body = T_gtworld_estworld * pose.T_world_body;
  return out;
}

}  // namespace cmap
