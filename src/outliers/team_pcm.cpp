#include "outliers/team_pcm.h"

#include <map>
#include <set>
#include <tuple>

#include "common/clock.h"
#include "graph/robot_subgraph.h"

namespace cmap::outliers {
namespace {

// Both robots' copies of a separator are the same measurement when they
// join the same vertices and agree to MergeSubgraphs' tolerance (upstream
// files round the two copies differently in the last digit).
constexpr double kSameCopy = kSeparatorCopyTolerance;

bool SameSeparator(const PoseConstraint& a, const PoseConstraint& b) {
  return a.from == b.from && a.to == b.to && TranslationDistance(a.T_from_to, b.T_from_to) <= kSameCopy &&
         RotationAngle(a.T_from_to, b.T_from_to) <= kSameCopy;
}

bool Contains(const std::map<std::pair<Key, Key>, std::vector<PoseConstraint>>& index, const PoseConstraint& c) {
  const auto it = index.find({c.from, c.to});
  if (it == index.end()) return false;
  for (const auto& other : it->second) if (SameSeparator(other, c)) return true;
  return false;
}

// Each robot pair's separators, each once: the copy of the robot that comes
// first in `team` (the lower id, as ReadMultiRobotFolder orders them).
std::map<std::pair<RobotId, RobotId>, std::vector<PoseConstraint>> SeparatorsByPair(
    const std::vector<RobotSubgraph>& team, int* total) {
  std::map<std::pair<RobotId, RobotId>, std::vector<PoseConstraint>> pairs;
  std::map<std::pair<Key, Key>, std::vector<PoseConstraint>> seen;
  for (const auto& sub : team) {
    for (const auto& c : sub.separators) {
      if (Contains(seen, c)) continue;
      seen[{c.from, c.to}].push_back(c);
      const RobotId other = KeyRobot(c.from) == sub.robot ? KeyRobot(c.to).value_or(-1)
                                                          : KeyRobot(c.from).value_or(-1);
      pairs[{std::min(sub.robot, other), std::max(sub.robot, other)}].push_back(c);
      ++*total;
    }
  }
  return pairs;
}

PairReport Report(const PcmResult& r, double cpu_seconds) {
  return {r.robot_a, r.robot_b, static_cast<int>(r.verdicts.size()), r.kept,
          r.inconsistent + r.invalid, r.invalid, r.exact, cpu_seconds};
}

}  // namespace

StatusOr<TeamPcmReport> FilterTeam(const TeamPcmOptions& options, std::vector<RobotSubgraph>* team) {
  CMAP_RETURN_IF_ERROR(options.pcm.Validate());
  std::map<RobotId, OdometryChain> chains;
  std::map<RobotId, const PoseGraph*> inner;
  for (const auto& sub : *team) {
    auto chain = OdometryChain::Build(sub.inner, options.pcm.segment_poses);
    if (!chain.ok()) return chain.status();
    chains.emplace(sub.robot, std::move(*chain));
    inner.emplace(sub.robot, &sub.inner);
  }
  TeamPcmReport report;
  std::map<std::pair<Key, Key>, std::vector<PoseConstraint>> drop_separators;
  if (options.separators) {
    const OdometryChain empty = *OdometryChain::Build(PoseGraph());
    for (const auto& [pair, separators] : SeparatorsByPair(*team, &report.separators)) {
      const auto a = chains.find(pair.first), b = chains.find(pair.second);
      const double start = ThreadCpuSeconds();
      // A pair with a robot outside the team: its separators are refused as
      // unknown vertices by the empty chain.
      auto result = SeparatorConsistency(pair.first, a == chains.end() ? empty : a->second, pair.second,
                                         b == chains.end() ? empty : b->second, separators, options.pcm);
      if (!result.ok()) return result.status();
      report.separator_pairs.push_back(Report(*result, ThreadCpuSeconds() - start));
      for (const auto* v : result->Rejected()) {
        drop_separators[{v->measurement.from, v->measurement.to}].push_back(v->measurement);
        report.rejected_separators.push_back(*v);
      }
    }
  }
  std::map<RobotId, PcmResult> closure_results;
  if (options.loop_closures) {
    for (const auto& sub : *team) {
      const double start = ThreadCpuSeconds();
      auto result = LoopClosureConsistency(sub.robot, sub.inner, options.pcm);
      if (!result.ok()) return result.status();
      if (result->verdicts.empty()) continue;
      report.loop_closures_total += static_cast<int>(result->verdicts.size());
      report.loop_closures.push_back(Report(*result, ThreadCpuSeconds() - start));
      for (const auto* v : result->Rejected()) report.rejected_loop_closures.push_back(*v);
      closure_results.emplace(sub.robot, std::move(*result));
    }
  }
  for (auto& sub : *team) {
    std::vector<PoseConstraint> kept;
    for (const auto& c : sub.separators) if (!Contains(drop_separators, c)) kept.push_back(c);
    sub.separators = std::move(kept);
    if (const auto it = closure_results.find(sub.robot); it != closure_results.end()) {
      sub.inner = WithoutRejected(sub.inner, it->second);
    }
  }
  return report;
}

}  // namespace cmap::outliers
