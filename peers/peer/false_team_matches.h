// False team matches on request: what a matcher fooled by perceptual aliasing reports, so
// that outlier rejection can be measured end to end over DDS (issue 15). `cmap-peer
// --false-team-matches N` adds them to its own team matches, and `cmap swarm` sets N from a
// simulation scenario's `outliers.false_team_matches` (docs/DATASET.md).
//
// Each pairs one of this robot's keyframes with another robot's keyframe that lies at least
// `min_apart_m` away in the team estimate the summaries went out at, so the two robots never
// met there, by a relative pose that looks like a match: level, any heading, 1 to 8 m apart
// horizontally and within 0.3 m in height, with the information a true match carries.
// Nothing marks them afterwards; a scorer tells them from true matches by ground truth.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/pose3.h"
#include "graph/key.h"
#include "graph/pose_graph.h"

namespace cmap::peers {

struct KeyframePose {
  Key key = 0;
  Pose3 T_team_keyframe;
};

// The information of a 5 cm, 0.5 deg match: what a false match carries when the robot made
// no true one to copy.
Matrix6d TypicalMatchInformation();

// Up to `count` false separators from `others` (from) to `own` (to), the same for the same
// seed and keyframes in whatever order they are given. Fewer when too few pairs lie far
// enough apart; no pair is drawn twice.
std::vector<PoseConstraint> DrawFalseTeamMatches(int count, std::uint64_t seed, const std::vector<KeyframePose>& own,
                                                 const std::vector<KeyframePose>& others,
                                                 const Matrix6d& information, double min_apart_m = 40.0);

}  // namespace cmap::peers
