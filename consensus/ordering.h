// The deterministic schedule every agent computes for itself from the live
// set and the separator counts the agents publish, so all agree without a
// leader and recompute it the same way when a robot leaves or joins.
//
// Sequence (distributed-mapper's flagged ordering, per connected component):
// the lowest live robot id starts and holds the gauge; then, repeatedly, the
// robots with separators into the sequence so far are appended, most
// separators first (ties: higher id first, as distributed-mapper's multimap
// iterates). A robot in a component of its own starts it and holds that
// component's gauge.
// Colours: in sequential mode each robot has its own colour (its position);
// otherwise greedy colouring along the sequence (each robot above the
// lowest colour of its earlier neighbours, so every robot but a gauge holder
// has a lower-colour neighbour), so robots that share no separator update in
// the same sweep. A robot of colour c solves sweep s
// after its neighbours of lower colour solved s.
#pragma once

#include <map>
#include <set>
#include <vector>

#include "graph/key.h"

namespace cmap::consensus {

// adjacency[a][b]: separators between a and b, as robot a reports them.
using Adjacency = std::map<RobotId, std::map<RobotId, int>>;

struct Schedule {
  std::vector<RobotId> sequence;
  std::map<RobotId, int> colour;
  std::set<RobotId> gauge_holders;
  int num_colours = 0;
};

Schedule ComputeSchedule(const std::set<RobotId>& live, const Adjacency& adjacency, bool sequential);

// The lowest robot of each connected component of `robots` (a separator
// reported in either direction connects two robots): the robots that hold a
// gauge. ComputeSchedule's holders are these; when a robot is lost mid-round
// its component may split, and each part needs a holder of its own, or its
// local solves and its share of the coarse system have a free gauge.
std::set<RobotId> GaugeHolders(const std::set<RobotId>& robots, const Adjacency& adjacency);

}  // namespace cmap::consensus
