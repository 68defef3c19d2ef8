#include "consensus/ordering.h"

#include <algorithm>

namespace cmap::consensus {
namespace {

int Separators(const Adjacency& adjacency, RobotId a, RobotId b) {
  const auto row = adjacency.find(a);
  if (row == adjacency.end()) return 0;
  const auto it = row->second.find(b);
  return it == row->second.end() ? 0 : it->second;
}

}  // namespace

std::set<RobotId> GaugeHolders(const std::set<RobotId>& robots, const Adjacency& adjacency) {
  std::set<RobotId> holders, reached;
  for (RobotId start : robots) {
    if (reached.count(start)) continue;
    holders.insert(start);
    std::vector<RobotId> frontier{start};
    reached.insert(start);
    while (!frontier.empty()) {
      const RobotId r = frontier.back();
      frontier.pop_back();
      for (RobotId other : robots) {
        if (reached.count(other)) continue;
        if (Separators(adjacency, r, other) > 0 || Separators(adjacency, other, r) > 0) {
          reached.insert(other);
          frontier.push_back(other);
        }
      }
    }
  }
  return holders;
}

Schedule ComputeSchedule(const std::set<RobotId>& live, const Adjacency& adjacency, bool sequential) {
  Schedule schedule;
  std::set<RobotId> placed;
  while (placed.size() < live.size()) {
    RobotId start = -1;
    for (RobotId r : live)
      if (!placed.count(r)) {
        start = r;
        break;
      }
    schedule.sequence.push_back(start);
    schedule.gauge_holders.insert(start);
    placed.insert(start);
    for (;;) {
      std::vector<std::pair<int, RobotId>> candidates;  // (separators into sequence, robot)
      for (RobotId r : live) {
        if (placed.count(r)) continue;
        int anchors = 0;
        for (RobotId p : placed) anchors += Separators(adjacency, r, p);
        if (anchors > 0) candidates.emplace_back(anchors, r);
      }
      if (candidates.empty()) break;
      std::sort(candidates.begin(), candidates.end(), std::greater<>());
      for (const auto& [count, r] : candidates) {
        schedule.sequence.push_back(r);
        placed.insert(r);
      }
    }
  }
  for (size_t i = 0; i < schedule.sequence.size(); ++i) {
    const RobotId r = schedule.sequence[i];
    int colour = static_cast<int>(i);
    if (!sequential) {
      // Above the lowest colour among earlier neighbours, so that in sweep 1
      // every robot but the gauge holder has a solved neighbour to lean on.
      std::set<int> taken;
      int floor = schedule.gauge_holders.count(r) ? 0 : -1;
      int lowest = schedule.num_colours;
      for (const auto& [other, c] : schedule.colour) {
        if (Separators(adjacency, r, other) > 0 || Separators(adjacency, other, r) > 0) {
          taken.insert(c);
          lowest = std::min(lowest, c);
        }
      }
      colour = floor == 0 ? 0 : lowest + 1;
      while (taken.count(colour)) ++colour;
    }
    schedule.colour[r] = colour;
    schedule.num_colours = std::max(schedule.num_colours, colour + 1);
  }
  return schedule;
}

}  // namespace cmap::consensus
