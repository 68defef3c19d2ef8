// Splitting a centralised graph into robots, for benchmarks and tests on
// single-file datasets.
#pragma once

#include <vector>

#include "common/status.h"
#include "graph/robot_subgraph.h"

namespace cmap::consensus {

// dpgo's multi-robot convention: vertices in key order are cut into `robots`
// contiguous blocks of (nearly) equal size. Each vertex is re-keyed
// MakeKey(robot, original key), so KeyIndex() recovers the original id. Fails
// for robots < 1, more robots than vertices or than kMaxRobots, or keys that
// already carry robot characters.
StatusOr<std::vector<RobotSubgraph>> SplitContiguous(const PoseGraph& graph, int robots);

}  // namespace cmap::consensus
