#include "graph/robot_subgraph.h"

#include <map>

namespace cmap {

StatusOr<PoseGraph> MergeSubgraphs(const std::vector<RobotSubgraph>& robots) {
  PoseGraph merged;
  for (const auto& sub : robots) {
    for (const auto& [key, pose] : sub.inner.poses()) CMAP_RETURN_IF_ERROR(merged.AddPose(key, pose));
  }
  for (const auto& sub : robots) {
    for (const auto& c : sub.inner.constraints()) CMAP_RETURN_IF_ERROR(merged.AddConstraint(c));
    for (Key k : sub.inner.fixed()) CMAP_RETURN_IF_ERROR(merged.SetFixed(k));
    for (const AttitudePrior& prior : sub.inner.attitude_priors())
      CMAP_RETURN_IF_ERROR(merged.AddAttitudePrior(prior));
  }
  std::map<std::pair<Key, Key>, const PoseConstraint*> separators;
  for (const auto& sub : robots) {
    for (const auto& c : sub.separators) {
      const auto [it, inserted] = separators.emplace(std::make_pair(c.from, c.to), &c);
      if (!inserted && (TranslationDistance(it->second->T_from_to, c.T_from_to) > 1e-6 ||
                        RotationAngle(it->second->T_from_to, c.T_from_to) > 1e-6)) {
        return InvalidArgument("separator " + KeyToString(c.from) + "->" + KeyToString(c.to) +
                               " differs between the two robots' copies");
      }
    }
  }
  for (const auto& [keys, c] : separators) {
    if (Status s = merged.AddConstraint(*c); !s.ok()) return InvalidArgument("separator: " + s.message());
  }
  return merged;
}

}  // namespace cmap
