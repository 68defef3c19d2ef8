#include "matching/landmark_store.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace cmap::matching {
namespace {

double DescriptorDistance(const float* a, const float* b, int dim) {
  double d2 = 0.0;
  for (int i = 0; i < dim; ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    d2 += d * d;
  }
  return std::sqrt(d2);
}

}  // namespace

std::size_t LandmarkStore::CellHash::operator()(const Cell& c) const {
  // Teschner et al. 2003 spatial hash.
  return (static_cast<std::size_t>(c.x()) * 73856093u) ^
         (static_cast<std::size_t>(c.y()) * 19349663u) ^
         (static_cast<std::size_t>(c.z()) * 83492791u);
}

LandmarkStore::LandmarkStore(const LandmarkStoreOptions& options) : options_(options) {
  assert(options_.IsValid(nullptr));
}

LandmarkStore::Cell LandmarkStore::CellOf(const Eigen::Vector3d& p) const {
  return (p / options_.index_cell_size_m).array().floor().cast<int>();
}

void LandmarkStore::AddToIndex(int index) const {
  index_[CellOf(landmarks_[static_cast<std::size_t>(index)].position_in_enu)].push_back(index);
}

void LandmarkStore::EnsureIndex() const {
  if (!index_dirty_) return;
  index_.clear();
  for (int i = 0; i < size(); ++i) AddToIndex(i);
  index_dirty_ = false;
}

template <typename Visit>
void LandmarkStore::ForEachNear(const Eigen::Vector3d& center, double radius_m,
                                Visit&& visit) const {
  EnsureIndex();
  const Eigen::Array3d lo = ((center.array() - radius_m) / options_.index_cell_size_m).floor();
  const Eigen::Array3d hi = ((center.array() + radius_m) / options_.index_cell_size_m).floor();
  const double cells = (hi - lo + 1.0).prod();
  const bool representable = lo.abs().maxCoeff() < 1e9 && hi.abs().maxCoeff() < 1e9;
  if (!representable || cells > static_cast<double>(index_.size())) {
    // A window wider than the map: walking the occupied cells is cheaper.
    for (const auto& [cell, members] : index_) {
      const Eigen::Array3d c = cell.template cast<double>().array();
      if ((c >= lo).all() && (c <= hi).all()) {
        for (int i : members) visit(i);
      }
    }
    return;
  }
  const Cell first = lo.cast<int>().matrix();
  const Cell last = hi.cast<int>().matrix();
  for (int x = first.x(); x <= last.x(); ++x) {
    for (int y = first.y(); y <= last.y(); ++y) {
      for (int z = first.z(); z <= last.z(); ++z) {
        const auto it = index_.find(Cell(x, y, z));
        if (it == index_.end()) continue;
        for (int i : it->second) visit(i);
      }
    }
  }
}

bool LandmarkStore::HasSimilarNeighbor(const Eigen::Vector3d& p_enu, std::uint32_t robot_id,
                                       DescriptorKind kind,
                                       const float* descriptor) const {
  const double r2 = options_.dedup_radius_m * options_.dedup_radius_m;
  const int dim = DescriptorDimension(kind);
  bool found = false;
  ForEachNear(p_enu, options_.dedup_radius_m, [&](int i) {
    const Landmark& l = landmarks_[static_cast<std::size_t>(i)];
    if (found || l.kind != kind || l.keyframe.robot_id != robot_id ||
        (l.position_in_enu - p_enu).squaredNorm() > r2)
      return;
    found = DescriptorDistance(l.descriptor.data(), descriptor, dim) <=
            options_.dedup_max_descriptor_distance;
  });
  return found;
}

StatusOr<InsertStats> LandmarkStore::Insert(const LandmarkSummary& summary) {
  CMAP_RETURN_IF_ERROR(ValidateSummary(summary));
  const KeyframeId keyframe{summary.robot_id, summary.keyframe_id};
  const Pose3 T_enu_keyframe = summary.T_enu_keyframe.Normalized();
  const auto known = keyframe_poses_.find(keyframe);
  if (known != keyframe_poses_.end() && (TranslationDistance(known->second, T_enu_keyframe) > 0.0 ||
                                         RotationAngle(known->second, T_enu_keyframe) > 0.0)) {
    CMAP_RETURN_IF_ERROR(UpdateKeyframePose(keyframe, T_enu_keyframe));
  }
  keyframe_poses_[keyframe] = T_enu_keyframe;
  std::vector<int>& members = keyframe_landmarks_[keyframe];

  const int dim = DescriptorDimension(summary.descriptor_kind);
  InsertStats stats;
  for (std::size_t k = 0; k < summary.num_keypoints(); ++k) {
    const Eigen::Vector3d p_keyframe(summary.keypoints_xyz[3 * k], summary.keypoints_xyz[3 * k + 1],
                                     summary.keypoints_xyz[3 * k + 2]);
    const Eigen::Vector3d p_enu = T_enu_keyframe * p_keyframe;
    const float* descriptor = summary.descriptors.data() + k * static_cast<std::size_t>(dim);
    if (HasSimilarNeighbor(p_enu, summary.robot_id, summary.descriptor_kind, descriptor)) {
      ++stats.merged;
      continue;
    }
    Landmark landmark;
    landmark.position_in_enu = p_enu;
    landmark.position_in_keyframe = p_keyframe;
    landmark.keyframe = keyframe;
    landmark.kind = summary.descriptor_kind;
    landmark.descriptor.assign(descriptor, descriptor + dim);
    landmarks_.push_back(std::move(landmark));
    members.push_back(size() - 1);
    if (!index_dirty_) AddToIndex(size() - 1);
    ++stats.added;
  }
  return stats;
}

Status LandmarkStore::UpdateKeyframePose(const KeyframeId& keyframe, const Pose3& T_enu_keyframe) {
  const auto pose = keyframe_poses_.find(keyframe);
  if (pose == keyframe_poses_.end()) {
    return NotFound("keyframe " + std::to_string(keyframe.keyframe_id) + " of robot " +
                    std::to_string(keyframe.robot_id) + " is not in the landmark store");
  }
  if (!T_enu_keyframe.IsValid(1e-3)) return InvalidArgument("invalid keyframe pose");
  pose->second = T_enu_keyframe.Normalized();
  for (int i : keyframe_landmarks_[keyframe]) {
    Landmark& l = landmarks_[static_cast<std::size_t>(i)];
    l.position_in_enu = pose->second * l.position_in_keyframe;
  }
  index_dirty_ = true;
  return Status::Ok();
}

std::vector<int> LandmarkStore::QueryWindow(const Eigen::Vector3d& center_in_enu, double radius_m,
                                            DescriptorKind kind) const {
  std::vector<int> found;
  if (!(radius_m > 0.0) || !std::isfinite(radius_m) || !center_in_enu.allFinite()) return found;
  const double r2 = radius_m * radius_m;
  ForEachNear(center_in_enu, radius_m, [&](int i) {
    const Landmark& l = landmarks_[static_cast<std::size_t>(i)];
    if (l.kind == kind && (l.position_in_enu - center_in_enu).squaredNorm() <= r2) {
      found.push_back(i);
    }
  });
  std::sort(found.begin(), found.end());
  return found;
}

const Pose3* LandmarkStore::KeyframePose(const KeyframeId& keyframe) const {
  const auto it = keyframe_poses_.find(keyframe);
  return it == keyframe_poses_.end() ? nullptr : &it->second;
}

}  // namespace cmap::matching
