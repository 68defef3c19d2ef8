// The PCM generator's labels for its spoiled sets (data README): in robot a's
// file, the separators to each robot b > a list the pair's inliers first and as
// many outliers after. Shared by the PCM tests in one process and over DDS.
#pragma once

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "graph/robot_subgraph.h"

namespace cmap::outliers::testing {

// The outliers' [from, to] pairs; `separators` (if given) counts every
// labelled separator.
inline std::set<std::pair<Key, Key>> GeneratorOutliers(const std::vector<RobotSubgraph>& team,
                                                       int* separators = nullptr) {
  std::set<std::pair<Key, Key>> outliers;
  for (const auto& sub : team) {
    std::map<RobotId, std::vector<std::pair<Key, Key>>> by_other;
    for (const auto& c : sub.separators) {
      const RobotId other = *KeyRobot(c.from) == sub.robot ? *KeyRobot(c.to) : *KeyRobot(c.from);
      if (other > sub.robot) by_other[other].push_back({c.from, c.to});
    }
    for (const auto& [other, list] : by_other) {
      if (separators) *separators += static_cast<int>(list.size());
      for (size_t n = list.size() / 2; n < list.size(); ++n) outliers.insert(list[n]);
    }
  }
  return outliers;
}

}  // namespace cmap::outliers::testing
