// The agent's message handling and schedule: when to solve, when a sweep is
// final, when to move to the next phase. The numerics are in local_problem.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "consensus/agent.h"
#include "consensus/agent_state.h"
#include "consensus/local_problem.h"
#include "geometry/so3.h"

namespace cmap::consensus {
namespace {

bool FiniteValues(const RotationEstimates& m) {
  return std::all_of(m.values.begin(), m.values.end(), [](const auto& v) { return v.second.allFinite(); });
}
bool FiniteValues(const PoseUpdates& m) {
  return std::all_of(m.values.begin(), m.values.end(), [](const auto& v) { return v.second.allFinite(); });
}
bool FiniteValues(const PoseEstimates& m) {
  return std::all_of(m.values.begin(), m.values.end(),
                     [](const auto& v) { return ValidatePose(v.second).ok(); });
}

// Finite, variables of valid robots, pinned ones the sender's, and every
// off-diagonal block between one of the sender's variables and another: a
// sender only knows of its own constraints.
bool WellFormed(const CoarseContribution& m) {
  auto mine = [&](Key v) { return KeyRobot(v) == m.header.sender; };
  for (const auto& b : m.hessian) {
    if (!KeyRobot(b.row) || !KeyRobot(b.col) || b.row > b.col) return false;
    if (b.row != b.col && !mine(b.row) && !mine(b.col)) return false;
    if (!b.H.allFinite()) return false;
  }
  return std::all_of(m.pinned.begin(), m.pinned.end(), mine) &&
         std::all_of(m.gradient.begin(), m.gradient.end(),
                     [&](const auto& g) { return KeyRobot(g.first) && g.second.allFinite(); });
}

}  // namespace

std::set<RobotId> Agent::LiveSet() const {
  const State& s = *state_;
  std::set<RobotId> live{s.problem.robot};
  for (RobotId r : s.transport->LiveRobots()) {
    const auto it = s.peers.find(r);
    const double heard = it == s.peers.end() ? s.start_s : it->second.heard_at_s;
    if (s.now_s - heard <= s.options.silence_timeout_s) live.insert(r);
  }
  return live;
}

void Agent::Count(const Message& message) {
  const std::size_t bytes = WireBytes(message);
  summary_.bytes_sent += bytes;
  summary_.bytes_sent_by_type[static_cast<int>(TypeOf(message))] += bytes;
}

void Agent::HandleMessage(const Message& message) {
  State& s = *state_;
  const Header& h = HeaderOf(message);
  if (h.sender == s.problem.robot || h.sender < 0 || h.sender >= kMaxRobots) {
    if (h.sender != s.problem.robot) ++summary_.messages_rejected;
    return;
  }
  State::PeerView& peer = s.peers[h.sender];
  if (h.incarnation < peer.incarnation) return;  // from a previous life of that robot
  if (h.incarnation > peer.incarnation) {
    const bool restarted = peer.incarnation != 0;
    peer = State::PeerView{};
    peer.incarnation = h.incarnation;
    s.views[h.sender] = State::NeighbourView{};
    if (restarted) StartRoundNumber(s.round + 1);
  }
  peer.heard_at_s = s.now_s;
  if (h.round > s.round) StartRoundNumber(h.round);
  if (h.round < s.round) return;  // stale content; liveness is all it tells
  if (s.lost.count(h.sender)) {
    // This round went on without it (it was paused, or its link or our view
    // of it lapsed), so it can no longer follow the sweeps it missed, and
    // the two sides may have judged a sweep with different reports. Only a
    // new round puts everyone back in lockstep.
    StartRoundNumber(s.round + 1);
    return;
  }
  if (!peer.in_round && s.scheduled && !s.schedule.colour.count(h.sender)) {
    StartRoundNumber(s.round + 1);  // a robot the schedule does not know joined
  }
  if (const auto* status = std::get_if<PeerStatus>(&message)) {
    if (!std::isfinite(status->change) || !std::isfinite(status->cost)) {
      ++summary_.messages_rejected;
      return;
    }
    // Only a status carries the sender's adjacency, so only a status admits
    // it to the schedule: an estimate that overtook it must not.
    peer.in_round = true;
    peer.warm = status->warm;
    peer.anchored = status->anchored;
    peer.adjacency.clear();
    for (const auto& [r, n] : status->neighbours) peer.adjacency[r] = static_cast<int>(n);
    peer.reports[{h.phase, h.sweep}] = {status->change, status->cost};
    return;
  }
  if (const auto* coarse = std::get_if<CoarseContribution>(&message)) {
    if (!WellFormed(*coarse) || h.phase != Phase::kRefine || h.sweep == 0) {
      ++summary_.messages_rejected;
      return;
    }
    peer.coarse[h.sweep] = *coarse;  // from every robot, neighbour or not
    return;
  }
  if (!s.adjacency.count(h.sender)) return;  // not a neighbour: nothing to use
  State::NeighbourView& view = s.views[h.sender];
  // A vertex of another robot than the sender, or a non-finite value, spoils
  // the whole message. A vertex of the sender's that no separator of ours
  // touches is skipped and counted: the sender holds a separator we lack
  // (one robot's file lists it and the other's not), and refusing the
  // message would stall the sweep for good.
  auto accept = [&](const auto& m, auto& store) {
    for (const auto& [key, value] : m.values) {
      if (KeyRobot(key) != h.sender) {
        ++summary_.messages_rejected;
        return;
      }
    }
    if (!FiniteValues(m)) {
      ++summary_.messages_rejected;
      return;
    }
    auto& newest = view.sweep[h.phase];
    if (h.sweep < newest) return;
    newest = h.sweep;
    for (const auto& [key, value] : m.values) {
      if (s.neighbour_keys.count(key)) {
        store[key] = value;
      } else {
        ++summary_.values_ignored;
      }
    }
  };
  if (const auto* m = std::get_if<RotationEstimates>(&message)) accept(*m, view.rotations);
  if (const auto* m = std::get_if<PoseUpdates>(&message)) accept(*m, view.updates);
  if (const auto* m = std::get_if<PoseEstimates>(&message)) accept(*m, view.poses);
}

void Agent::StartRoundNumber(std::uint32_t round) {
  State& s = *state_;
  s.round = round;
  s.phase = Phase::kRotation;
  s.sweep = 0;
  s.decided = true;
  s.scheduled = false;
  s.announced = false;
  s.no_convergence = false;
  s.lost.clear();
  s.last_estimates.clear();
  s.recent_status.clear();
  for (const auto& [key, pose] : s.poses) s.relaxed[key] = pose.R();
  for (auto& [r, view] : s.views) view.sweep.clear();
  for (auto& [r, peer] : s.peers) {
    peer.reports.clear();
    peer.coarse.clear();
    peer.in_round = false;
  }
  s.coarse_sent = 0;
  s.own_reports.clear();
  const auto bytes = summary_.bytes_sent;
  const auto by_type = summary_.bytes_sent_by_type;
  const auto rejected = summary_.messages_rejected;
  const auto ignored = summary_.values_ignored;
  summary_ = AgentSummary{};
  summary_.bytes_sent = bytes;
  summary_.bytes_sent_by_type = by_type;
  summary_.messages_rejected = rejected;
  summary_.values_ignored = ignored;
  summary_.round = round;
}

void Agent::Announce() {
  State& s = *state_;
  s.announced = true;
  Publish(0.0, 0.0);  // sweep 0 of the rotation phase: the initial guess
}

bool Agent::TrySchedule(const std::set<RobotId>& live) {
  State& s = *state_;
  Adjacency adjacency;
  adjacency[s.problem.robot] = s.adjacency;
  for (RobotId r : live) {
    if (r == s.problem.robot) continue;
    const auto it = s.peers.find(r);
    if (it == s.peers.end() || !it->second.in_round) return false;
    adjacency[r] = it->second.adjacency;
  }
  s.schedule = ComputeSchedule(live, adjacency, s.options.mode == Mode::kDgs);
  s.scheduled = true;
  // Every agent sees the same statuses here, so all skip or none does.
  bool warm = s.options.mode == Mode::kFull && s.options.warm_start_rounds && Warm();
  for (RobotId r : live) warm &= r == s.problem.robot || s.peers.at(r).warm;
  if (warm) {
    s.phase = Phase::kRefine;
    s.sweep = 0;
    s.decided = true;
  }
  return true;
}

bool Agent::TrySolve(const std::set<RobotId>& live) {
  State& s = *state_;
  const std::uint32_t next = s.sweep + 1;
  if (IsCoarseSweep(next)) return TryCoarse(live, next);
  const int mine = s.schedule.colour.at(s.problem.robot);
  for (const auto& [n, count] : s.adjacency) {
    const auto c = s.schedule.colour.find(n);
    if (!live.count(n) || c == s.schedule.colour.end() || c->second >= mine) continue;
    const auto& sweeps = s.views[n].sweep;
    const auto it = sweeps.find(s.phase);
    if (it == sweeps.end() || it->second < next) return false;
  }
  double change = 0.0, cost = 0.0;
  if (Status st = Solve(next, &change, &cost); !st.ok()) {
    summary_.termination = Termination::kFailure;
    summary_.message = st.message();
    return false;
  }
  FinishSweep(next, change, cost);
  return true;
}

void Agent::FinishSweep(std::uint32_t sweep, double change, double cost) {
  State& s = *state_;
  s.sweep = sweep;
  s.decided = false;
  s.own_reports[{s.phase, sweep}] = {change, cost};
  if (s.phase == Phase::kRotation) summary_.sweeps_rotation = static_cast<int>(sweep);
  if (s.phase == Phase::kPose) summary_.sweeps_pose = static_cast<int>(sweep);
  if (s.phase == Phase::kRefine) summary_.sweeps_refine = static_cast<int>(sweep);
  Publish(change, cost);
}

bool Agent::TryDecide(const std::set<RobotId>& live) {
  State& s = *state_;
  // Keyed by robot so that every agent sums the costs in the same order: the
  // decision compares a cost decrease with a tolerance, and sums taken in
  // different orders differ in the last bits, which once let one agent stop
  // a sweep before the others and left them waiting for it.
  std::map<RobotId, SweepReport> reports{{s.problem.robot, s.own_reports.at({s.phase, s.sweep})}};
  std::map<RobotId, SweepReport> previous;
  if (s.sweep > 1) previous[s.problem.robot] = s.own_reports.at({s.phase, s.sweep - 1});
  for (RobotId r : s.schedule.sequence) {
    if (r == s.problem.robot || !live.count(r)) continue;
    const auto& peer = s.peers[r];
    const auto it = peer.reports.find({s.phase, s.sweep});
    if (it == peer.reports.end()) return false;
    reports[r] = it->second;
    const auto prev = peer.reports.find({s.phase, s.sweep - 1});
    if (prev != peer.reports.end()) previous[r] = prev->second;
    if (s.adjacency.count(r) && s.views[r].sweep[s.phase] < s.sweep) return false;
  }
  bool final = false;
  const AgentOptions& o = s.options;
  if (s.phase == Phase::kRefine) {
    double cost = 0, before = 0, step = 0;
    for (const auto& [r, report] : reports) {
      cost += report.cost;
      step = std::max(step, report.change);
    }
    for (const auto& [r, report] : previous) before += report.cost;
    // A coarse sweep only says the rigid modes are settled, not the team.
    // GNC: only the cost of TLS itself, two sweeps running, may end stage 3.
    final = s.sweep >= 2 && !IsCoarseSweep(s.sweep) && OnTls(s.sweep - 1) && previous.size() == reports.size() &&
            before - cost <= o.refine_relative_decrease * cost && step <= o.refine_step_m;
  } else {
    const double tol = s.phase == Phase::kRotation ? o.rotation_change_tolerance : o.pose_change_tolerance;
    final = s.sweep >= 2 && std::all_of(reports.begin(), reports.end(),
                                        [tol](const auto& r) { return r.second.change <= tol; });
  }
  const bool initialising = o.mode == Mode::kFull && s.phase != Phase::kRefine;
  const bool capped = static_cast<int>(s.sweep) >= o.max_sweeps_per_phase;
  if (initialising && static_cast<int>(s.sweep) >= o.full_mode_initialisation_sweeps) final = true;
  for (RobotId r : s.schedule.sequence)
    if (!live.count(r)) s.lost.insert(r);
  if (final || capped) {
    EnterPhase(NextPhase(s.phase, o.mode), final);
  } else {
    s.decided = true;
  }
  return true;
}

bool Agent::Step(double now_s) {
  State& s = *state_;
  if (!s.started) {
    s.started = true;
    s.start_s = now_s;
  }
  s.now_s = now_s;
  while (auto m = s.transport->Receive()) HandleMessage(*m);
  if (summary_.termination == Termination::kFailure) return false;
  const std::set<RobotId> live = LiveSet();
  bool progressed = false;
  if (!s.announced) {
    Announce();
    progressed = true;
  }
  if (!s.scheduled) progressed |= TrySchedule(live);
  if (s.scheduled && s.phase != Phase::kDone && !s.decided) progressed |= TryDecide(live);
  if (s.scheduled && s.phase != Phase::kDone && s.decided) progressed |= TrySolve(live);
  if (progressed) {
    s.last_activity_s = now_s;
  } else if (now_s - s.last_activity_s > s.options.resend_interval_s) {
    Resend();
    s.last_activity_s = now_s;
  }
  return progressed;
}

void Agent::StartRound() { StartRoundNumber(state_->round + 1); }

Status Agent::AddSeparator(const PoseConstraint& separator) {
  State& s = *state_;
  CMAP_RETURN_IF_ERROR(CheckSeparator(s.problem, separator));
  PoseConstraint stored = separator;
  stored.kind = ConstraintKind::kSeparator;
  s.problem.separators.push_back(stored);
  s.IndexSeparators();
  StartRound();
  return Status::Ok();
}

Status Agent::RemoveSeparator(Key from, Key to) {
  State& s = *state_;
  auto& all = s.problem.separators;
  const auto it = std::find_if(all.begin(), all.end(), [&](const PoseConstraint& c) {
    return c.from == from && c.to == to;
  });
  if (it == all.end()) {
    return NotFound(fmt::format("no separator {}->{} to remove", KeyToString(from), KeyToString(to)));
  }
  all.erase(it);
  s.IndexSeparators();
  StartRound();
  return Status::Ok();
}

Status Agent::Extend(const std::map<Key, Pose3>& poses, const std::vector<PoseConstraint>& inner,
                     const std::vector<AttitudePrior>& priors) {
  State& s = *state_;
  // On a copy, so a bad vertex or edge leaves the agent as it was.
  PoseGraph grown = s.problem.inner;
  for (const auto& [key, pose] : poses) {
    if (KeyRobot(key) != s.problem.robot) {
      return InvalidArgument(fmt::format("vertex {} is not robot {}'s", KeyToString(key), s.problem.robot));
    }
    CMAP_RETURN_IF_ERROR(grown.AddPose(key, pose));
  }
  for (const PoseConstraint& c : inner) CMAP_RETURN_IF_ERROR(grown.AddConstraint(c));
  for (const AttitudePrior& prior : priors) CMAP_RETURN_IF_ERROR(grown.AddAttitudePrior(prior));
  s.problem.inner = std::move(grown);
  for (const auto& [key, pose] : poses) {
    s.poses[key] = pose;
    s.relaxed[key] = pose.R();
  }
  StartRound();
  return Status::Ok();
}

}  // namespace cmap::consensus
