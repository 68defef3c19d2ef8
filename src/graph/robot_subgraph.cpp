#include "graph/robot_subgraph.h"

#include <map>
#include <string>

namespace cmap {
namespace {

std::string CopiesDiffer(Key from, Key to, double dt, double dr, RobotId used) {
  return "separator " + KeyToString(from) + "->" + KeyToString(to) + ": the two robots' copies differ by " +
         std::to_string(dt) + " m and " + std::to_string(dr) + " rad; robot " + std::to_string(used) + "'s is used";
}

}  // namespace

StatusOr<PoseGraph> MergeSubgraphs(const std::vector<RobotSubgraph>& robots, std::vector<std::string>* warnings) {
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
  // Per vertex pair: the copy kept and the robot that held it.
  std::map<std::pair<Key, Key>, std::pair<const PoseConstraint*, RobotId>> separators;
  for (const auto& sub : robots) {
    for (const auto& c : sub.separators) {
      const auto [it, inserted] = separators.emplace(std::make_pair(c.from, c.to), std::make_pair(&c, sub.robot));
      if (inserted) continue;
      auto& [kept, holder] = it->second;
      if (holder == sub.robot) {
        return InvalidArgument("separator " + KeyToString(c.from) + "->" + KeyToString(c.to) + " appears twice in robot " +
                               std::to_string(sub.robot) + "'s list (parallel separators: see consensus::MergeTeam)");
      }
      const double dt = TranslationDistance(kept->T_from_to, c.T_from_to);
      const double dr = RotationAngle(kept->T_from_to, c.T_from_to);
      if (dt <= kSeparatorCopyTolerance && dr <= kSeparatorCopyTolerance) continue;
      if (KeyRobot(c.from) == sub.robot) {
        kept = &c;
        holder = sub.robot;
      }
      if (warnings) warnings->push_back(CopiesDiffer(c.from, c.to, dt, dr, holder));
    }
  }
  for (const auto& [keys, copy] : separators) {
    if (Status s = merged.AddConstraint(*copy.first); !s.ok()) return InvalidArgument("separator: " + s.message());
  }
  return merged;
}

void ReconcileSeparators(std::vector<RobotSubgraph>* robots, std::vector<std::string>* warnings) {
  std::map<RobotId, RobotSubgraph*> by_id;
  for (auto& sub : *robots) by_id[sub.robot] = &sub;
  // Every copy of every vertex pair, by the robot that lists it.
  std::map<std::pair<Key, Key>, std::map<RobotId, std::vector<std::size_t>>> copies;
  for (const auto& sub : *robots) {
    for (std::size_t i = 0; i < sub.separators.size(); ++i) {
      const auto& c = sub.separators[i];
      copies[{c.from, c.to}][sub.robot].push_back(i);
    }
  }
  std::vector<std::pair<RobotId, PoseConstraint>> missing;
  for (const auto& [pair, holders] : copies) {
    const auto owner = KeyRobot(pair.first), other = KeyRobot(pair.second);
    if (!owner || !other || !by_id.count(*owner) || !by_id.count(*other)) continue;
    bool parallel = false;
    for (const auto& [robot, list] : holders) parallel = parallel || list.size() > 1;
    if (parallel) continue;  // one robot lists the pair twice: MergeTeam's business
    const RobotId source = holders.count(*owner) ? *owner : *other;
    const PoseConstraint& kept = by_id[source]->separators[holders.at(source).front()];
    for (RobotId r : {*owner, *other}) {
      const auto it = holders.find(r);
      if (it == holders.end()) {
        missing.emplace_back(r, kept);
        continue;
      }
      PoseConstraint& copy = by_id[r]->separators[it->second.front()];
      const double dt = TranslationDistance(copy.T_from_to, kept.T_from_to);
      const double dr = RotationAngle(copy.T_from_to, kept.T_from_to);
      if (r == source || (dt <= kSeparatorCopyTolerance && dr <= kSeparatorCopyTolerance)) continue;
      if (warnings) warnings->push_back(CopiesDiffer(pair.first, pair.second, dt, dr, source));
      copy = kept;
    }
  }
  for (auto& [robot, c] : missing) {
    if (warnings) {
      warnings->push_back("separator " + KeyToString(c.from) + "->" + KeyToString(c.to) + " is listed by robot " +
                          std::to_string(robot == *KeyRobot(c.from) ? *KeyRobot(c.to) : *KeyRobot(c.from)) +
                          " only; robot " + std::to_string(robot) + " is given it too");
    }
    by_id[robot]->separators.push_back(c);
  }
}

}  // namespace cmap
