#include "evaluation/association.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cmap {
namespace {

std::vector<double> Stamps(const Trajectory& trajectory) {
  std::vector<double> stamps;
  stamps.reserve(trajectory.size());
  for (const auto& pose : trajectory) stamps.push_back(pose.stamp_s);
  return stamps;
}

// Index of the stamp nearest to `t` in the sorted, non-empty `stamps`; the
// earlier one on a tie.
std::size_t NearestIndex(const std::vector<double>& stamps, double t) {
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return 0;
  if (it == stamps.end()) return stamps.size() - 1;
  const std::size_t after = static_cast<std::size_t>(it - stamps.begin());
  return (t - stamps[after - 1] <= stamps[after] - t) ? after - 1 : after;
}

Status NoOverlapError(const Trajectory& gt, const Trajectory& est, double max_dt_s) {
  return InvalidArgument(fmt::format(
      "no estimate stamp lies within {} s of a ground-truth stamp (ground truth spans "
      "[{:.6f}, {:.6f}] s with {} poses, estimate [{:.6f}, {:.6f}] s with {} poses); "
      "check that both use the same clock and unit",
      max_dt_s, gt.front().stamp_s, gt.back().stamp_s, gt.size(), est.front().stamp_s,
      est.back().stamp_s, est.size()));
}

}  // namespace

Status CheckStampsOrdered(const Trajectory& trajectory, const char* name) {
  if (trajectory.empty()) return InvalidArgument(fmt::format("{} trajectory is empty", name));
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    if (trajectory[i].stamp_s < trajectory[i - 1].stamp_s) {
      return InvalidArgument(fmt::format(
          "{} stamps decrease at pose {} ({:.9f} s after {:.9f} s); sort the file by time", name,
          i, trajectory[i].stamp_s, trajectory[i - 1].stamp_s));
    }
  }
  return Status::Ok();
}

StatusOr<Association> Associate(const Trajectory& gt, const Trajectory& est, double max_dt_s) {
  if (!std::isfinite(max_dt_s) || max_dt_s < 0.0) {
    return InvalidArgument(fmt::format("max time difference {} s must be finite and >= 0", max_dt_s));
  }
  CMAP_RETURN_IF_ERROR(CheckStampsOrdered(gt, "ground truth"));
  CMAP_RETURN_IF_ERROR(CheckStampsOrdered(est, "estimate"));

  const std::vector<double> gt_stamps = Stamps(gt);
  Association association;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const std::size_t j = NearestIndex(gt_stamps, est[i].stamp_s);
    const AssociatedPair pair{j, i, est[i].stamp_s - gt_stamps[j]};
    if (std::abs(pair.dt_s) > max_dt_s) continue;
    // Sorted inputs make the nearest gt index non-decreasing in i, so a
    // repeated gt pose can only collide with the last pair kept.
    auto& pairs = association.pairs;
    if (!pairs.empty() && pairs.back().gt_index == j) {
      if (std::abs(pair.dt_s) < std::abs(pairs.back().dt_s)) pairs.back() = pair;
      continue;
    }
    pairs.push_back(pair);
  }
  if (association.pairs.empty()) return NoOverlapError(gt, est, max_dt_s);
  return association;
}

}  // namespace cmap
