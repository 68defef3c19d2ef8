// A trajectory read between its samples: the pose at any stamp inside it,
// interpolated on SE(3), which is how a real recording's odometry (50-100 Hz)
// and ground truth are read at a scan's own stamp.
//
// The interpolation runs along the SE(3) geodesic between the two samples
// either side, T_a * ExpSE3(alpha * LogSE3(T_a^-1 * T_b)): constant body
// velocity between samples, exact at each sample. Pure and thread-safe.
#pragma once

#include <string>

#include "common/status.h"
#include "io/trajectory_io.h"

namespace cmap {

// The pose of `trajectory` (stamps strictly increasing) at `stamp_s`.
// InvalidArgument when the stamp lies outside [first, last] stamp, or when the
// two samples around it are more than `max_gap_s` apart (an odometry gap:
// nothing says what happened in it); the message names the stamps. A stamp
// within 1 us of a sample returns that sample.
StatusOr<Pose3> PoseAt(const Trajectory& trajectory, double stamp_s, double max_gap_s);

// The relative pose from the body at `from_s` to the body at `to_s`,
// T_from_to, both read by PoseAt.
StatusOr<Pose3> RelativePose(const Trajectory& trajectory, double from_s, double to_s, double max_gap_s);

// `trajectory` read at each stamp of `at` where PoseAt can read it (the
// others are left out), in the order of `at`.
Trajectory ResampleAt(const Trajectory& trajectory, const Trajectory& at, double max_gap_s);

}  // namespace cmap
