#include "matching/types.h"

#include <algorithm>
#include <cmath>

namespace cmap::matching {
namespace {

bool AllFinite(const std::vector<float>& values) {
  return std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
}

}  // namespace

const char* DescriptorKindName(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kFpfh33:
      return "fpfh33";
    case DescriptorKind::kShotColor1344:
      return "shot_color1344";
  }
  return "unknown";
}

int DescriptorDimension(DescriptorKind kind) {
  switch (kind) {
    case DescriptorKind::kFpfh33:
      return 33;
    case DescriptorKind::kShotColor1344:
      return 1344;
  }
  return 0;
}

Status ValidateSummary(const LandmarkSummary& summary) {
  const int dim = DescriptorDimension(summary.descriptor_kind);
  if (dim == 0) {
    return InvalidArgument("landmark summary: unknown descriptor kind " +
                           std::to_string(static_cast<int>(summary.descriptor_kind)));
  }
  if (summary.keypoints_xyz.size() % 3 != 0) {
    return InvalidArgument("landmark summary: " + std::to_string(summary.keypoints_xyz.size()) +
                           " keypoint floats is not a multiple of 3");
  }
  const std::size_t expected = summary.num_keypoints() * static_cast<std::size_t>(dim);
  if (summary.descriptors.size() != expected) {
    return InvalidArgument("landmark summary: " + std::to_string(summary.descriptors.size()) +
                           " descriptor floats, expected " + std::to_string(expected));
  }
  if (!AllFinite(summary.keypoints_xyz) || !AllFinite(summary.descriptors)) {
    return InvalidArgument("landmark summary: non-finite keypoint or descriptor value");
  }
  if (!summary.T_enu_keyframe.IsValid(1e-3) || !std::isfinite(summary.stamp_s)) {
    return InvalidArgument("landmark summary: invalid keyframe pose or stamp");
  }
  return Status::Ok();
}

LandmarkSummary MakeLandmarkSummary(std::uint32_t robot_id, std::uint64_t keyframe_id,
                                    double stamp_s, const Pose3& T_enu_keyframe,
                                    const FeatureSet& features) {
  LandmarkSummary summary;
  summary.robot_id = robot_id;
  summary.keyframe_id = keyframe_id;
  summary.stamp_s = stamp_s;
  summary.T_enu_keyframe = T_enu_keyframe.Normalized();
  summary.descriptor_kind = features.kind;
  summary.keypoints_xyz.reserve(3 * features.size());
  for (const Eigen::Vector3f& p : features.keypoints) {
    summary.keypoints_xyz.insert(summary.keypoints_xyz.end(), {p.x(), p.y(), p.z()});
  }
  summary.descriptors = features.descriptors;
  return summary;
}

}  // namespace cmap::matching
