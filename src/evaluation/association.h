// Timestamp association between a ground-truth and an estimated trajectory,
// the way evo associates TUM files (evo.core.sync.associate_trajectories).
//
// Stamps are in seconds and must be comparable (same clock, same unit). Both
// functions are pure and thread-safe.
#pragma once

#include <cstddef>
#include <vector>

#include "common/status.h"
#include "io/trajectory_io.h"

namespace cmap {

// One matched pose: gt[gt_index] and est[est_index] are taken to be the same
// instant; dt_s = est stamp - gt stamp, |dt_s| <= the tolerance used.
struct AssociatedPair {
  std::size_t gt_index = 0;
  std::size_t est_index = 0;
  double dt_s = 0.0;
};

// Matched pairs sorted by increasing stamp; both gt_index and est_index are
// strictly increasing along the vector, and no index appears twice.
struct Association {
  std::vector<AssociatedPair> pairs;
};

// Checks that `trajectory` is non-empty and its stamps never decrease.
// `name` ("ground truth", "estimate") prefixes the message. Fails with
// kInvalidArgument naming the first out-of-order index and its stamps.
Status CheckStampsOrdered(const Trajectory& trajectory, const char* name);

// For each estimate stamp, the nearest ground-truth stamp (ties go to the
// earlier one) if it lies within max_dt_s. When several estimates pick the same
// ground-truth pose, only the closest in time keeps it (ties: the earlier
// estimate), so the result is one-to-one.
//
// Fails with kInvalidArgument when max_dt_s is negative or not finite, when
// either trajectory is empty or has decreasing stamps (CheckStampsOrdered), and
// when no pair is found; that message gives both stamp ranges, since the usual
// cause is two clocks or units (s vs ns) that do not overlap.
StatusOr<Association> Associate(const Trajectory& gt, const Trajectory& est, double max_dt_s);

}  // namespace cmap
