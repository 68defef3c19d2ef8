// RobotSubgraph: one robot's share of a multi-robot pose graph, all that a
// robot knows of the team problem before any messages arrive.
#pragma once

#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"

namespace cmap {

// `inner` holds the robot's own vertices and the constraints between them
// (and absolute constraints). `separators` holds every constraint between
// one of its vertices and another robot's vertex; that other vertex is not
// in `inner`.
struct RobotSubgraph {
  RobotId robot = 0;
  PoseGraph inner;
  std::vector<PoseConstraint> separators;
};

// The centralised graph: every robot's vertices and inner constraints, and
// each separator once (both robots hold a copy; the copies must agree to
// 1e-6 m and rad).
StatusOr<PoseGraph> MergeSubgraphs(const std::vector<RobotSubgraph>& robots);

}  // namespace cmap
