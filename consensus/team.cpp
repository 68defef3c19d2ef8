#include "consensus/team.h"

#include <algorithm>
#include <chrono>
#include <set>

namespace cmap::consensus {
namespace {

bool AllDone(const std::vector<std::unique_ptr<Agent>>& agents, const InProcessBus& bus) {
  for (const auto& a : agents)
    if (bus.IsAlive(a->robot()) && !a->done()) return false;
  return true;
}

}  // namespace

StatusOr<PoseGraph> MergeTeam(const std::vector<RobotSubgraph>& team) {
  std::vector<RobotSubgraph> inner = team;
  std::set<RobotId> robots;
  for (auto& sub : inner) {
    sub.separators.clear();
    robots.insert(sub.robot);
  }
  auto merged = MergeSubgraphs(inner);
  if (!merged.ok()) return merged.status();
  for (const auto& sub : team) {
    for (const auto& c : sub.separators) {
      const auto from_robot = KeyRobot(c.from);
      const bool owner_absent = !from_robot || !robots.count(*from_robot);
      if (sub.inner.HasPose(c.from) || owner_absent) CMAP_RETURN_IF_ERROR(merged->AddConstraint(c));
    }
  }
  return merged;
}

StatusOr<PoseGraph> SurvivorsGraph(const std::vector<RobotSubgraph>& team,
                                   const std::set<RobotId>& dead,
                                   const std::map<Key, Pose3>& held) {
  auto is_dead = [&](Key key) {
    const auto robot = KeyRobot(key);
    return robot && dead.count(*robot) > 0;
  };
  std::vector<RobotSubgraph> survivors;
  std::vector<PoseConstraint> to_held;  // each once: only its survivor holds it now
  for (const RobotSubgraph& sub : team) {
    if (dead.count(sub.robot)) continue;
    RobotSubgraph s = sub;
    std::erase_if(s.separators, [&](const PoseConstraint& c) {
      const Key far = s.inner.HasPose(c.from) ? c.to : c.from;
      if (!is_dead(far)) return false;
      if (held.count(far)) to_held.push_back(c);
      return true;
    });
    survivors.push_back(std::move(s));
  }
  auto merged = MergeTeam(survivors);
  if (!merged.ok()) return merged.status();
  for (const PoseConstraint& c : to_held) {
    const Key far = is_dead(c.from) ? c.from : c.to;
    if (!merged->HasPose(far)) {
      CMAP_RETURN_IF_ERROR(merged->AddPose(far, held.at(far)));
      CMAP_RETURN_IF_ERROR(merged->SetFixed(far));
    }
    CMAP_RETURN_IF_ERROR(merged->AddConstraint(c));
  }
  return merged;
}

StatusOr<TeamResult> RunTeam(const std::vector<RobotSubgraph>& team, const TeamOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<RobotId> ids;
  for (const auto& sub : team) ids.push_back(sub.robot);
  InProcessBus bus(ids, options.faults);
  std::vector<std::unique_ptr<Agent>> agents;
  for (const auto& sub : team) {
    auto agent = Agent::Create(sub, options.agent, bus.Endpoint(sub.robot));
    if (!agent.ok()) return agent.status();
    agents.push_back(std::move(*agent));
  }
  double t = 0.0;
  while (!AllDone(agents, bus)) {
    if (t > options.max_time_s)
      return Internal("team did not finish within the simulated time cap");
    bus.SetTime(t);
    for (const auto& [robot, when] : options.kill_at_s)
      if (t >= when) bus.Kill(robot);
    std::vector<Agent*> live;
    for (auto& a : agents)
      if (bus.IsAlive(a->robot())) live.push_back(a.get());
    bus.HoldSends();
    const auto step = [&](int i) { live[static_cast<std::size_t>(i)]->Step(t); };
    if (options.pool) {
      options.pool->ParallelFor(static_cast<int>(live.size()), step);
    } else {
      for (std::size_t i = 0; i < live.size(); ++i) step(static_cast<int>(i));
    }
    bus.ReleaseHeld();
    for (const Agent* a : live) {
      if (a->summary().termination == Termination::kFailure) {
        return Internal("robot " + std::to_string(a->robot()) + ": " + a->summary().message);
      }
    }
    t += options.tick_s;
  }
  TeamResult result;
  result.simulated_s = t;
  result.converged = true;
  std::vector<RobotSubgraph> final_team = team;
  for (size_t i = 0; i < agents.size(); ++i) {
    const AgentSummary& s = agents[i]->summary();
    const bool alive = bus.IsAlive(agents[i]->robot());
    result.agents.push_back(s);
    result.alive.push_back(alive);
    if (alive) {
      result.converged &= s.termination == Termination::kConverged ||
                          (s.termination == Termination::kPeerLost && !options.kill_at_s.empty());
    }
    result.sweeps_rotation = std::max(result.sweeps_rotation, s.sweeps_rotation);
    result.sweeps_pose = std::max(result.sweeps_pose, s.sweeps_pose);
    result.sweeps_refine = std::max(result.sweeps_refine, s.sweeps_refine);
    result.sweeps_coarse = std::max(result.sweeps_coarse, s.sweeps_coarse);
    result.bytes_total += s.bytes_sent;
    result.bytes_max_robot = std::max<std::uint64_t>(result.bytes_max_robot, s.bytes_sent);
    for (const auto& [key, pose] : agents[i]->estimate()) {
      CMAP_RETURN_IF_ERROR(final_team[i].inner.SetPose(key, pose));
    }
  }
  auto merged = MergeTeam(final_team);
  if (!merged.ok()) return merged.status();
  result.estimate = std::move(*merged);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cmap::consensus
