// The agent's local solves for each phase, its phase transitions and what it
// publishes. See agent.h for the method.
#include <algorithm>
#include <cmath>

#include "consensus/agent.h"
#include "consensus/agent_state.h"
#include "consensus/coarse.h"
#include "consensus/local_problem.h"
#include "geometry/so3.h"

namespace cmap::consensus {
namespace {

bool SelfAnchored(const RobotSubgraph& problem) {
  return !problem.inner.fixed().empty() || problem.inner.HasAbsoluteConstraints();
}

// The gauge: the holder fixes its lowest vertex unless its connected part of
// the team is anchored already (fixed vertices or absolute constraints on
// any of its robots, ComponentAnchored).
LocalAnchors Anchors(const RobotSubgraph& problem, bool gauge_holder) {
  LocalAnchors anchors;
  anchors.fixed = problem.inner.fixed();
  if (gauge_holder && anchors.fixed.empty() && problem.inner.num_poses() > 0) {
    anchors.fixed.insert(problem.inner.poses().begin()->first);
    anchors.gauge.insert(problem.inner.poses().begin()->first);
  }
  return anchors;
}

// Refine sweep k's level in the GNC schedule (agent.h).
int GncLevel(const AgentOptions& o, std::uint32_t sweep) {
  return static_cast<int>((std::max(sweep, 1u) - 1) / static_cast<std::uint32_t>(o.gnc_sweeps_per_level));
}

std::uint64_t ChunkPoses(const AgentOptions& o) { return static_cast<std::uint64_t>(o.coarse_chunk_poses); }

template <typename Value>
double ChangeNorm(const std::map<Key, Value>& before, const std::map<Key, Value>& after) {
  double sum = 0.0;
  for (const auto& [key, value] : after) sum += (value - before.at(key)).squaredNorm();
  return std::sqrt(sum);
}

// Blends `target` into `estimate` by gamma (gamma = 1: Gauss-Seidel).
template <typename Value>
void Relax(double gamma, const std::map<Key, Value>& target, std::map<Key, Value>* estimate) {
  for (const auto& [key, value] : target) {
    auto& e = (*estimate)[key];
    e = gamma == 1.0 ? value : Value(e + gamma * (value - e));
  }
}

}  // namespace

Status Agent::Solve(std::uint32_t sweep, double* change, double* cost) {
  State& s = *state_;
  const LocalAnchors anchors = Anchors(s.problem, HoldsGauge() && !ComponentAnchored());
  const bool flagged = s.options.flagged_initialisation;
  auto solved = [&](RobotId n, Phase p) {
    const auto it = s.views[n].sweep.find(p);
    return it != s.views[n].sweep.end() && it->second >= (flagged ? 1u : 0u);
  };
  if (s.phase == Phase::kRotation) {
    std::map<Key, Eigen::Matrix3d> neighbours;
    for (auto& [n, view] : s.views) {
      if (s.adjacency.count(n) && solved(n, Phase::kRotation)) {
        neighbours.insert(view.rotations.begin(), view.rotations.end());
      }
    }
    auto next = SolveLocalRotations(s.problem, anchors, s.options.weights, s.relaxed, neighbours);
    if (!next.ok()) return next.status();
    *change = ChangeNorm(s.relaxed, *next);
    Relax(s.options.gamma, *next, &s.relaxed);
    return Status::Ok();
  }
  if (s.phase == Phase::kPose) {
    // Flagged initialisation skips neighbours that have not solved stage 2
    // yet; without it their correction counts as zero.
    std::map<Key, Vector6d> neighbours;
    for (auto& [n, view] : s.views) {
      if (!s.adjacency.count(n)) continue;
      const bool has = solved(n, Phase::kPose) && view.sweep.at(Phase::kPose) >= 1;
      if (flagged && !has) continue;
      for (Key key : s.neighbour_keys) {
        if (KeyRobot(key) != n || !s.R_star.count(key)) continue;
        const auto it = view.updates.find(key);
        neighbours[key] = (has && it != view.updates.end()) ? it->second : Vector6d::Zero();
      }
    }
    std::map<Key, Pose3> fixed;
    for (Key k : anchors.fixed) fixed[k] = s.poses.at(k);
    auto next = SolveLocalPoseUpdates(s.problem, anchors, s.options.weights, s.R_star, fixed, neighbours);
    if (!next.ok()) return next.status();
    *change = ChangeNorm(s.updates, *next);
    Relax(s.options.gamma, *next, &s.updates);
    return Status::Ok();
  }
  const std::map<Key, Pose3> neighbours = NeighbourPoses();
  auto result = SolveLocalRefinement(s.problem, anchors, RefineLosses(sweep), s.poses, neighbours);
  if (!result.ok()) return result.status();
  // Over-relaxation on the manifold: block Gauss-Seidel crawls along weakly
  // coupled directions between robots, and extrapolating each block's step
  // shortens that tail (SOR; converges for gamma in (0, 2) on the quadratic model).
  const double g = s.options.refine_gamma;
  double step = 0.0;
  for (auto& [key, pose] : s.poses) {
    const Pose3& target = result->poses.at(key);
    const Eigen::Vector3d dw = LogSO3(pose.R().transpose() * target.R());
    const Pose3 next =
        Pose3(Eigen::Quaterniond(pose.rotation * Eigen::Quaterniond(ExpSO3(g * dw))).normalized(),
              Eigen::Vector3d(pose.translation + g * (target.translation - pose.translation)));
    step = std::max(step, TranslationDistance(pose, next));
    pose = next;
  }
  *change = step;
  *cost = LocalCost(s.problem, s.poses, neighbours);
  return Status::Ok();
}

// A robot lost mid-round may split its component. A survivor whose part
// no longer reaches a gauge holder takes the gauge itself when it is the
// lowest robot of that part, unless the lost robot still pins it: what the
// agent holds of a silent neighbour in the current phase (its rotations,
// its stage-2 corrections, its poses) stays fixed in the local solves.
// Only the lowest robot's own view is consulted, so a part in which another
// member holds a lost robot's estimates but the lowest does not ends up
// with two fixed references; every agent decides this for itself, the same
// way, from the live set and the exchanged adjacency.
bool Agent::HoldsGauge() const {
  const State& s = *state_;
  const RobotId me = s.problem.robot;
  if (s.schedule.gauge_holders.count(me)) return true;
  if (s.lost.empty()) return false;
  Adjacency adjacency{{me, s.adjacency}};
  std::set<RobotId> survivors;
  for (RobotId r : s.schedule.sequence) {
    if (s.lost.count(r)) continue;
    survivors.insert(r);
    if (const auto it = s.peers.find(r); r != me && it != s.peers.end()) adjacency[r] = it->second.adjacency;
  }
  if (!GaugeHolders(survivors, adjacency).count(me)) return false;
  for (RobotId n : s.lost) {
    const auto it = s.views.find(n);
    if (!s.adjacency.count(n) || it == s.views.end()) continue;
    const auto& view = it->second;
    const auto swept = view.sweep.find(s.phase);
    const bool solved = swept != view.sweep.end() && swept->second >= 1;
    if (s.phase == Phase::kRotation && solved && !view.rotations.empty()) return false;
    if (s.phase == Phase::kPose && solved && !view.updates.empty()) return false;
    if (s.phase == Phase::kRefine && !view.poses.empty()) return false;
  }
  return true;
}

// Whether any robot connected to this one through separators (over the
// robots of this round's schedule, by the adjacency their statuses carry)
// is anchored: then nobody in the component fixes a gauge vertex. Every
// member decides it the same way from the same statuses.
bool Agent::ComponentAnchored() const {
  const State& s = *state_;
  const RobotId me = s.problem.robot;
  std::set<RobotId> members(s.schedule.sequence.begin(), s.schedule.sequence.end());
  for (RobotId r : s.lost) members.erase(r);
  auto adjacency_of = [&](RobotId r) -> const std::map<RobotId, int>* {
    if (r == me) return &s.adjacency;
    const auto it = s.peers.find(r);
    return it == s.peers.end() ? nullptr : &it->second.adjacency;
  };
  auto anchored = [&](RobotId r) {
    if (r == me) return SelfAnchored(s.problem);
    const auto it = s.peers.find(r);
    return it != s.peers.end() && it->second.anchored;
  };
  std::set<RobotId> seen{me};
  std::vector<RobotId> frontier{me};  // depth-first over the component
  while (!frontier.empty()) {
    const RobotId r = frontier.back();
    frontier.pop_back();
    if (anchored(r)) return true;
    const auto* row = adjacency_of(r);
    if (!row) continue;
    for (const auto& [n, count] : *row) {
      if (count > 0 && members.count(n) && seen.insert(n).second) frontier.push_back(n);
    }
  }
  return false;
}

std::map<Key, Pose3> Agent::NeighbourPoses() const {
  std::map<Key, Pose3> neighbours;
  for (const auto& [n, view] : state_->views)
    if (state_->adjacency.count(n)) neighbours.insert(view.poses.begin(), view.poses.end());
  return neighbours;
}

std::map<Key, Pose3> Agent::HeldPoses() const {
  const State& s = *state_;
  std::map<Key, Pose3> held;
  if (s.phase != Phase::kRefine && s.phase != Phase::kDone) return held;
  const std::set<RobotId> live = LiveSet();
  for (const auto& [n, view] : s.views) {
    if (s.adjacency.count(n) && (s.lost.count(n) || !live.count(n))) held.insert(view.poses.begin(), view.poses.end());
  }
  return held;
}

bool Agent::IsCoarseSweep(std::uint32_t sweep) const {
  const int k = state_->options.coarse_interval;
  return state_->phase == Phase::kRefine && k > 0 && sweep % static_cast<std::uint32_t>(k) == 0;
}

SolverOptions Agent::RefineLosses(std::uint32_t sweep) const {
  const SolverOptions& local = state_->options.local_solver;
  if (!local.UsesGnc()) return local;
  SolverOptions at = local.WithGncMu(local.gnc.Mu(GncLevel(state_->options, sweep)));
  at.graduate = false;
  return at;
}

bool Agent::OnTls(std::uint32_t sweep) const {
  const AgentOptions& o = state_->options;
  return !o.local_solver.UsesGnc() || GncLevel(o, sweep) >= o.local_solver.gnc.Levels();
}

// A coarse sweep has two steps: broadcast this agent's share of the coarse
// system (at everyone's poses of the previous sweep, which nobody changes
// before it has every share), then, once the shares of every live robot
// are in, solve the same system as everyone else and move its own chunks.
// Neighbours' views move by their chunks' motions, which is what they publish.
bool Agent::TryCoarse(const std::set<RobotId>& live, std::uint32_t sweep) {
  State& s = *state_;
  const RobotId me = s.problem.robot;
  if (s.coarse_sent != sweep) {
    const LocalAnchors anchors = Anchors(s.problem, HoldsGauge());
    std::set<RobotId> silent;  // neighbours whose half of a separator nobody sends
    for (const auto& [n, count] : s.adjacency) {
      if (!live.count(n)) silent.insert(n);
    }
    s.own_coarse =
        ComputeCoarseContribution(s.problem, anchors.fixed, ChunkPoses(s.options),
                                  RefineLosses(sweep), s.poses, NeighbourPoses(), silent);
    s.own_coarse.header = Header{me, s.incarnation, s.round, s.phase, sweep};
    s.coarse_sent = sweep;
    s.transport->Broadcast(s.own_coarse);
    Count(s.own_coarse);
    return true;
  }
  std::map<RobotId, CoarseContribution> shares{{me, s.own_coarse}};
  std::set<RobotId> team;
  for (RobotId r : s.schedule.sequence) {
    if (!live.count(r)) continue;
    team.insert(r);
    if (r == me) continue;
    auto& coarse = s.peers[r].coarse;
    const auto it = coarse.find(sweep);
    if (it == coarse.end()) return false;
    shares[r] = it->second;
    coarse.erase(coarse.begin(), it);
  }
  auto delta = SolveCoarse(shares, team);
  if (!delta.ok()) {
    summary_.termination = Termination::kFailure;
    summary_.message = delta.status().message();
    return false;
  }
  const std::map<Key, Pose3> before = s.poses;
  ApplyCoarseCorrection(*delta, ChunkPoses(s.options), &s.poses);
  double step = 0.0;
  for (const auto& [key, pose] : s.poses) step = std::max(step, TranslationDistance(before.at(key), pose));
  for (auto& [n, view] : s.views) {
    // A neighbour that finished this sweep first has sent its moved poses already.
    const auto newest = view.sweep.find(Phase::kRefine);
    const bool moved = newest != view.sweep.end() && newest->second >= sweep;
    if (s.adjacency.count(n) && team.count(n) && !moved) {
      ApplyCoarseCorrection(*delta, ChunkPoses(s.options), &view.poses);
    }
  }
  ++summary_.sweeps_coarse;
  FinishSweep(sweep, step, LocalCost(s.problem, s.poses, NeighbourPoses()));
  return true;
}

void Agent::EnterPhase(Phase phase, bool converged) {
  State& s = *state_;
  if (!converged) s.no_convergence = true;
  if (s.phase == Phase::kRotation) {
    // Stage 2 linearises at the projected stage-1 rotations, its own and
    // its neighbours' (which it projects itself from what they sent).
    s.R_star.clear();
    for (const auto& [key, M] : s.relaxed) s.R_star[key] = ProjectToSO3(M);
    for (const auto& [n, view] : s.views) {
      if (!s.adjacency.count(n)) continue;
      for (const auto& [key, M] : view.rotations) s.R_star[key] = ProjectToSO3(M);
    }
    const LocalAnchors anchors = Anchors(s.problem, HoldsGauge());
    for (const auto& [key, pose] : s.poses) {
      s.updates[key] = Vector6d::Zero();
      if (anchors.fixed.count(key)) {
        s.R_star[key] = pose.R();
        s.updates[key].head<3>() = pose.translation;
      }
    }
  } else if (s.phase == Phase::kPose) {
    for (auto& [key, pose] : s.poses) pose = RetractUpdate(s.R_star.at(key), s.updates.at(key));
    for (auto& [n, view] : s.views) {
      // A neighbour already in stage 3 sent its own poses; they arrived early
      // and are newer than what its stage-2 corrections give.
      if (view.sweep.count(Phase::kRefine)) continue;
      view.poses.clear();
      if (!s.adjacency.count(n) || !view.sweep.count(Phase::kPose)) continue;
      for (const auto& [key, d] : view.updates)
        if (s.R_star.count(key)) view.poses[key] = RetractUpdate(s.R_star.at(key), d);
    }
  }
  if (s.phase == Phase::kRefine) {
    s.refined_with.emplace();
    for (const auto& [n, count] : s.adjacency) s.refined_with->insert(n);
  }
  s.phase = phase;
  s.sweep = 0;
  s.decided = true;
  if (phase == Phase::kDone) {
    // A capped stage is NO_CONVERGENCE even when a robot was lost on the way:
    // PEER_LOST says the survivors converged, and they did not.
    if (s.no_convergence) {
      summary_.termination = Termination::kNoConvergence;
      if (!s.lost.empty()) summary_.message = "hit the sweep cap, " + std::to_string(s.lost.size()) + " robot(s) silent";
    } else if (!s.lost.empty()) {
      summary_.termination = Termination::kPeerLost;
      summary_.message = "converged without " + std::to_string(s.lost.size()) + " silent robot(s)";
    } else {
      summary_.termination = Termination::kConverged;
    }
    std::map<Key, Pose3> neighbours;
    for (auto& [n, view] : s.views) neighbours.insert(view.poses.begin(), view.poses.end());
    summary_.local_cost = LocalCost(s.problem, s.poses, neighbours);
    Publish(0.0, summary_.local_cost);
  }
}

bool Agent::Warm() const {
  const State& s = *state_;
  if (!s.refined_with) return false;
  // A robot met for the first time may sit in another frame entirely; only
  // the chordal initialisation brings it in from arbitrarily far.
  return std::all_of(s.adjacency.begin(), s.adjacency.end(),
                     [&](const auto& a) { return s.refined_with->count(a.first) > 0; });
}

void Agent::Publish(double change, double cost) {
  State& s = *state_;
  Header h{s.problem.robot, s.incarnation, s.round, s.phase, s.sweep};
  auto& sent = s.last_estimates[s.phase];
  sent.clear();
  for (const auto& [n, keys] : s.shared_with) {
    Message m;
    if (s.phase == Phase::kRotation) {
      RotationEstimates e{h, {}};
      for (Key k : keys) e.values.emplace_back(k, s.relaxed.at(k));
      m = std::move(e);
    } else if (s.phase == Phase::kPose) {
      PoseUpdates e{h, {}};
      for (Key k : keys) e.values.emplace_back(k, s.updates.at(k));
      m = std::move(e);
    } else {
      PoseEstimates e{h, {}};
      for (Key k : keys) e.values.emplace_back(k, s.poses.at(k));
      m = std::move(e);
    }
    s.transport->Send(n, m);
    Count(m);
    sent.emplace_back(n, std::move(m));
  }
  PeerStatus status;
  status.header = h;
  status.change = change;
  status.cost = cost;
  const double tol = s.phase == Phase::kRotation ? s.options.rotation_change_tolerance
                                                 : s.options.pose_change_tolerance;
  status.converged = s.phase == Phase::kDone || (s.sweep > 0 && change <= tol);
  status.warm = Warm();
  status.anchored = SelfAnchored(s.problem);
  status.num_poses = static_cast<std::uint32_t>(s.problem.inner.num_poses());
  status.num_separators = static_cast<std::uint32_t>(s.problem.separators.size());
  for (const auto& [n, count] : s.adjacency) status.neighbours.emplace_back(n, count);
  s.transport->Broadcast(status);
  Count(status);
  auto& recent = s.recent_status[s.phase];
  recent[s.sweep] = status;
  while (recent.size() > 2) recent.erase(recent.begin());
}

void Agent::Resend() {
  State& s = *state_;
  // Everyone has decided every phase before the previous one (its first sweep
  // needed all their reports), so older phases need no resending.
  auto wanted = [&](Phase p) { return p == s.phase || NextPhase(p, s.options.mode) == s.phase; };
  for (const auto& [phase, sent] : s.last_estimates) {
    if (!wanted(phase)) continue;
    for (const auto& [n, m] : sent) {
      s.transport->Send(n, m);
      Count(m);
    }
  }
  // A peer still waiting for this share keeps everyone at this sweep.
  if (s.phase == Phase::kRefine && s.coarse_sent != 0 && s.coarse_sent >= s.sweep) {
    s.transport->Broadcast(s.own_coarse);
    Count(s.own_coarse);
  }
  for (const auto& [phase, recent] : s.recent_status) {
    if (!wanted(phase)) continue;
    for (const auto& [sweep, status] : recent) {
      s.transport->Broadcast(status);
      Count(status);
    }
  }
}

}  // namespace cmap::consensus
