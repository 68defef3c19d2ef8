// VertexChooser: step 1 of the front end (robot_front_end.h), which scans
// become vertices, decided from the odometry alone: a scan once
// keyframe_period_s, keyframe_distance_m of driving or keyframe_angle_deg of
// turning has passed since the last one chosen, at the odometry interpolated
// at its stamp.
//
// A value type with no other inputs, so two choosers fed the same odometry
// and asked about the same stamps choose the same scans: the front end holds
// one, and a live peer's intake (peers/peer/peer_live_input.h) runs another
// ahead of it, so that when the front end falls behind only scans between
// keyframes are dropped. Not thread-safe; one owner each.
#pragma once

#include <optional>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/trajectory_io.h"

namespace cmap::mapping {

struct VertexRule {
  double period_s = 1.0;
  double distance_m = 2.0;
  double angle_deg = 30.0;
  // A stamp between odometry samples further apart than this cannot be read.
  double odometry_max_gap_s = 0.5;
  // Time within this much of period_s counts as the period, so stamp jitter
  // does not skip a scan (a quarter of the sensor's scan interval).
  double slack_s = 0.025;
};

// Where a chosen scan is: its stamp, the distance driven by then, and the
// recorded odometry there.
struct VertexChoice {
  double stamp_s = 0.0;
  double path_m = 0.0;
  Pose3 T_odom_body;
};

class VertexChooser {
 public:
  enum class Verdict { kChosen, kNotDue, kOutsideOdometry };

  // `odometry`: T_odom_body at strictly increasing stamps (ReadDataset's
  // promise; AppendOdometry checks what comes later).
  explicit VertexChooser(const VertexRule& rule, Trajectory odometry = {});

  // A sample later than the last, finite, with a unit quaternion (within
  // 1e-3; normalised). INVALID_ARGUMENT otherwise, and nothing changes.
  Status AppendOdometry(const StampedPose& sample);
  const Trajectory& odometry() const { return odometry_; }
  // -inf before any sample.
  double newest_odometry_stamp_s() const;
  // The distance driven by `stamp_s` along the samples; INVALID_ARGUMENT
  // outside them.
  StatusOr<double> PathAt(double stamp_s) const;

  // What a scan at `stamp_s` would be next, with its place in `*choice`
  // when chosen. INVALID_ARGUMENT for a stamp inside an odometry gap.
  StatusOr<Verdict> Judge(double stamp_s, VertexChoice* choice) const;
  // `choice` (from Judge) becomes the last vertex.
  void Choose(const VertexChoice& choice) { last_ = choice; }
  // Forgets the last vertex: the next scan inside the odometry is chosen.
  void Reset() { last_.reset(); }

 private:
  VertexRule rule_;
  Trajectory odometry_;
  std::vector<double> path_m_;  // distance driven at each sample
  std::optional<VertexChoice> last_;
};

}  // namespace cmap::mapping
