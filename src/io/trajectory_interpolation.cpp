#include "io/trajectory_interpolation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cmap {
namespace {

constexpr double kSameStamp_s = 1e-6;

}  // namespace

StatusOr<Pose3> PoseAt(const Trajectory& trajectory, double stamp_s, double max_gap_s) {
  if (trajectory.empty() || !std::isfinite(stamp_s)) {
    return InvalidArgument(fmt::format("no pose at stamp {:.6f}: the trajectory is empty or the stamp not finite", stamp_s));
  }
  const double first = trajectory.front().stamp_s, last = trajectory.back().stamp_s;
  if (stamp_s < first - kSameStamp_s || stamp_s > last + kSameStamp_s) {
    return InvalidArgument(fmt::format("stamp {:.6f} is outside the trajectory's [{:.6f}, {:.6f}]", stamp_s, first, last));
  }
  auto after = std::lower_bound(trajectory.begin(), trajectory.end(), stamp_s,
                                [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (after != trajectory.end() && after->stamp_s - stamp_s <= kSameStamp_s) return after->T_world_body;
  if (after == trajectory.begin()) return after->T_world_body;  // within kSameStamp_s before the first
  const StampedPose& a = *std::prev(after);
  if (stamp_s - a.stamp_s <= kSameStamp_s || after == trajectory.end()) return a.T_world_body;
  const StampedPose& b = *after;
  if (b.stamp_s - a.stamp_s > max_gap_s) {
    return InvalidArgument(fmt::format("stamp {:.6f} falls in a gap of {:.3f} s between samples at {:.6f} and {:.6f} "
                                  "(more than the {:.3f} s allowed)",
                                  stamp_s, b.stamp_s - a.stamp_s, a.stamp_s, b.stamp_s, max_gap_s));
  }
  const double alpha = (stamp_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
  const Pose3 T_a_b = a.T_world_body.Inverse() * b.T_world_body;
  return a.T_world_body * ExpSE3(alpha * LogSE3(T_a_b));
}

StatusOr<Pose3> RelativePose(const Trajectory& trajectory, double from_s, double to_s, double max_gap_s) {
  auto from = PoseAt(trajectory, from_s, max_gap_s);
  if (!from.ok()) return from.status();
  auto to = PoseAt(trajectory, to_s, max_gap_s);
  if (!to.ok()) return to.status();
  return from->Inverse() * *to;
}

Trajectory ResampleAt(const Trajectory& trajectory, const Trajectory& at, double max_gap_s) {
  Trajectory out;
  for (const StampedPose& s : at) {
    if (auto pose = PoseAt(trajectory, s.stamp_s, max_gap_s); pose.ok()) out.push_back({s.stamp_s, *pose});
  }
  return out;
}

}  // namespace cmap
