// LandmarkStore: step 4, the landmarks of every keyframe a robot knows of,
// its own and (from summaries) the other robots', in the ENU frame.
//
// Each landmark keeps its position in its keyframe's frame and the store keeps
// each keyframe's current T_enu_keyframe, so that when the optimiser moves a
// keyframe (online mode) UpdateKeyframePose() moves its landmarks with it.
// Growth is bounded: a new landmark is skipped when one of the same robot
// and descriptor kind within dedup_radius_m already has a descriptor within
// dedup_max_descriptor_distance. The check stays within a robot so that what
// the store holds of each robot does not depend on the order summaries
// arrive in: online, other robots' summaries arrive while a robot is still
// mapping, and its own landmarks merged into theirs would hide its own places
// from its loop closures. Window queries use a voxel hash of
// index_cell_size_m cells over the ENU positions, rebuilt lazily after pose
// updates.
//
// Not thread-safe: one owner (the robot's matcher) at a time. Const methods
// may rebuild the index and so must not run concurrently either.
#pragma once

#include <cstdint>
#include <map>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

struct KeyframeId {
  std::uint32_t robot_id = 0;
  std::uint64_t keyframe_id = 0;
  auto operator<=>(const KeyframeId&) const = default;
};

struct Landmark {
  Eigen::Vector3d position_in_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_in_keyframe = Eigen::Vector3d::Zero();
  KeyframeId keyframe;
  DescriptorKind kind = DescriptorKind::kFpfh33;
  std::vector<float> descriptor;  // unit L2 norm, DescriptorDimension(kind) values
};

struct InsertStats {
  int added = 0;
  int merged = 0;  // skipped because a similar landmark is already near
};

class LandmarkStore {
 public:
  // Options must be valid (a programmer error otherwise).
  explicit LandmarkStore(const LandmarkStoreOptions& options);

  // Adds the summary's keypoints at T_enu_keyframe * keypoint and records the
  // keyframe's pose. INVALID_ARGUMENT, with the store unchanged, when
  // ValidateSummary fails. A summary of a known keyframe first moves that
  // keyframe's landmarks to the new pose; a re-sent summary then merges into
  // its own first copy (identical descriptors) instead of growing the store.
  StatusOr<InsertStats> Insert(const LandmarkSummary& summary);

  // Moves every landmark of `keyframe` to T_enu_keyframe * position_in_keyframe.
  // NOT_FOUND for a keyframe the store has never seen.
  Status UpdateKeyframePose(const KeyframeId& keyframe, const Pose3& T_enu_keyframe);

  // Indices of the landmarks of descriptor kind `kind` within radius_m of
  // center_in_enu, ascending. Empty for a non-positive or non-finite radius.
  std::vector<int> QueryWindow(const Eigen::Vector3d& center_in_enu, double radius_m,
                               DescriptorKind kind) const;

  const Landmark& landmark(int index) const { return landmarks_[static_cast<std::size_t>(index)]; }
  int size() const { return static_cast<int>(landmarks_.size()); }
  // Null when the keyframe is unknown.
  const Pose3* KeyframePose(const KeyframeId& keyframe) const;

 private:
  using Cell = Eigen::Vector3i;
  struct CellHash {
    std::size_t operator()(const Cell& c) const;
  };

  Cell CellOf(const Eigen::Vector3d& p) const;
  void EnsureIndex() const;
  // Calls visit(index) for every landmark in the cells overlapping the ball.
  template <typename Visit>
  void ForEachNear(const Eigen::Vector3d& center, double radius_m, Visit&& visit) const;
  bool HasSimilarNeighbor(const Eigen::Vector3d& p_enu, std::uint32_t robot_id, DescriptorKind kind,
                          const float* descriptor) const;
  void AddToIndex(int index) const;

  LandmarkStoreOptions options_;
  std::vector<Landmark> landmarks_;
  std::map<KeyframeId, Pose3> keyframe_poses_;
  std::map<KeyframeId, std::vector<int>> keyframe_landmarks_;
  // Lazily rebuilt spatial index over landmarks_[i].position_in_enu.
  mutable std::unordered_map<Cell, std::vector<int>, CellHash> index_;
  mutable bool index_dirty_ = false;
};

}  // namespace cmap::matching
