// RobotSubgraph: one robot's share of a multi-robot pose graph, all that a
// robot knows of the team problem before any messages arrive.
#pragma once

#include <string>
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

// Two robots' copies of one separator closer than this (m, and rad) are one
// measurement: third-party folders print the two copies with their own
// rounding (the sixth decimal of a quaternion differs in some).
inline constexpr double kSeparatorCopyTolerance = 1e-5;

// The centralised graph: every robot's vertices and inner constraints, and
// each separator once. Both robots hold a copy; copies that differ by more
// than kSeparatorCopyTolerance are resolved for the robot that owns the
// separator's `from` vertex (its copy is used), and `warnings`, when given,
// gets a line naming the separator and both differences. Fails on a
// separator listed twice by one robot (parallel separators: MergeTeam).
StatusOr<PoseGraph> MergeSubgraphs(const std::vector<RobotSubgraph>& robots,
                                   std::vector<std::string>* warnings = nullptr);

// Makes both robots of every separator hold the same copy, as the peers do
// over DDS (each publishes its separators and takes the other's): a
// separator one robot lists and the other not is given to the other, and
// copies that differ by more than kSeparatorCopyTolerance become the
// owner's (the robot of `from`). `warnings` gets a line for each. Pairs a
// robot lists twice (parallel separators) and separators to robots not in
// `robots` are left alone.
void ReconcileSeparators(std::vector<RobotSubgraph>* robots, std::vector<std::string>* warnings);

}  // namespace cmap
