#include "consensus/partition.h"

#include <map>
#include <string>

namespace cmap::consensus {

StatusOr<std::vector<RobotSubgraph>> SplitContiguous(const PoseGraph& graph, int robots) {
  const int n = graph.num_poses();
  if (robots < 1 || robots > kMaxRobots || robots > n) {
    return InvalidArgument("cannot split " + std::to_string(n) + " vertices into " +
                           std::to_string(robots) + " robots");
  }
  std::map<Key, Key> rekey;
  std::map<Key, RobotId> owner;
  int i = 0;
  for (const auto& [key, pose] : graph.poses()) {
    if (key > kIndexMask) return InvalidArgument("vertex " + KeyToString(key) + " already has a robot");
    const RobotId r = static_cast<RobotId>(static_cast<long long>(i++) * robots / n);
    rekey[key] = MakeKey(r, key);
    owner[rekey[key]] = r;
  }
  std::vector<RobotSubgraph> team(robots);
  for (RobotId r = 0; r < robots; ++r) team[r].robot = r;
  for (const auto& [key, pose] : graph.poses()) {
    CMAP_RETURN_IF_ERROR(team[owner[rekey[key]]].inner.AddPose(rekey[key], pose));
  }
  for (const auto& c : graph.constraints()) {
    PoseConstraint k = c;
    k.from = c.from == kEnuBaseKey ? kEnuBaseKey : rekey.at(c.from);
    k.to = rekey.at(c.to);
    if (k.from == kEnuBaseKey || owner[k.from] == owner[k.to]) {
      CMAP_RETURN_IF_ERROR(team[owner[k.to]].inner.AddConstraint(k));
      continue;
    }
    k.kind = ConstraintKind::kSeparator;
    team[owner[k.from]].separators.push_back(k);
    team[owner[k.to]].separators.push_back(k);
  }
  for (Key f : graph.fixed()) CMAP_RETURN_IF_ERROR(team[owner[rekey[f]]].inner.SetFixed(rekey[f]));
  return team;
}

}  // namespace cmap::consensus
