// PCM over a whole team held in one process (the benchmark, the centralised
// tools): every robot pair's separators and every robot's loop closures
// through pcm.h, and the rejected measurements taken out of the team.
//
// Each pair's result is SeparatorConsistency on the two robots' own inner
// graphs and the pair's separators only, the computation the two peers of
// a pair will each run on the data they exchange; this function only loops
// over the pairs. A separator held by both robots (as ReadMultiRobotFolder
// gives them) counts once: two copies joining the same vertices in the same
// direction and agreeing to 1e-6 m and rad are one measurement, and the
// lower robot's copy is the one tested; a rejection removes both copies.
// Separators that differ by more (parallel measurements) stay apart.
//
// Not thread-safe for one team; the team is modified in place.
#pragma once

#include <vector>

#include "graph/robot_subgraph.h"
#include "outliers/pcm.h"

namespace cmap::outliers {

struct PairReport {
  RobotId robot_a = 0;
  RobotId robot_b = 0;          // == robot_a for a robot's loop closures
  int measurements = 0;
  int kept = 0;
  int rejected = 0;             // inconsistent + invalid
  int invalid = 0;
  bool exact = false;
  double cpu_seconds = 0.0;     // this thread's CPU time for the pair (common/clock.h)
};

struct TeamPcmReport {
  std::vector<PairReport> separator_pairs;  // pairs with at least one separator, by (a, b)
  std::vector<PairReport> loop_closures;    // robots with at least one loop closure
  std::vector<MeasurementVerdict> rejected_separators;
  std::vector<MeasurementVerdict> rejected_loop_closures;
  int separators = 0;
  int loop_closures_total = 0;
};

struct TeamPcmOptions {
  PcmOptions pcm;
  bool separators = true;
  bool loop_closures = true;
};

// Runs PCM on every pair and robot and removes the rejected measurements
// from `team` (from both robots' separator lists; loop closures from the
// robot's inner graph). Fails (leaving `team` unchanged) on invalid options
// or a robot whose odometry chain cannot be built (an odometry edge with an
// information matrix that is not positive definite).
StatusOr<TeamPcmReport> FilterTeam(const TeamPcmOptions& options, std::vector<RobotSubgraph>* team);

}  // namespace cmap::outliers
