// Agent: one robot's side of the distributed pose-graph solver.
//
// An Agent owns its robot's vertices, inner constraints and separators (a
// RobotSubgraph) and the latest estimates it has received of its neighbours'
// separator vertices. It never sees another robot's inner edges. Each round
// runs three phases, each as Gauss-Seidel sweeps over the team:
//   1. rotations: the chordal relaxation solved exactly on the local
//      subgraph (sparse Cholesky), neighbours' rotations fixed, with
//      over-relaxation gamma and flagged initialisation;
//   2. poses: one Gauss-Newton step of the chordal pose problem linearised
//      at the stage-1 rotations (1 + 2 are the DGS of Choudhary et al.,
//      IJRR 2017);
//   3. refinement (full mode only): each agent solves its own subgraph with
//      Ceres and the constraints' robust losses, neighbours' separator poses
//      fixed, until the team cost stops decreasing (with gnc-tls losses
//      the sweeps also walk GNC's surrogates, as D-GNC does in
//      Kimera-Multi, before the cost may stop anything). Every
//      `coarse_interval`-th sweep is a coarse sweep instead (coarse.h): each
//      agent broadcasts its share of the Gauss-Newton system of one rigid
//      motion per chunk of `coarse_chunk_poses` key indices, every agent
//      sums the same shares of the live robots in robot order, solves the
//      same small sparse system and moves its own chunks. This moves the
//      soft modes spread over several robots that the local solves barely
//      touch; no agent leads and none reads another's graph.
// A later round (new separators, a robot back) in which every live agent
// already holds a refined estimate starts at stage 3 (warm_start_rounds).
// Sweep order comes from a rule every agent computes from the live set and
// the exchanged adjacency (ordering.h), so no agent is special; robots not
// adjacent update in the same sweep. Termination is decided by each agent
// from its peers' published status. A neighbour that falls silent keeps its
// last estimates; the rest carry on.
//
// Thread-compatible: one thread drives an Agent through Step().
#pragma once

#include <array>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "common/status.h"
#include "consensus/messages.h"
#include "consensus/transport.h"
#include "graph/pose_graph_solver.h"
#include "graph/robot_subgraph.h"

namespace cmap::consensus {

enum class Mode {
  kDgs,   // stages 1 + 2 only, as distributed-mapper
  kFull,  // stages 1 + 2 as initialisation, then nonlinear refinement
};

struct AgentOptions {
  Mode mode = Mode::kFull;
  // How stages 1 and 2 weigh constraints: unit (distributed-mapper) or from
  // the information matrices.
  ChordalWeights weights = ChordalWeights::kInformation;
  bool flagged_initialisation = true;
  double gamma = 1.0;  // over-relaxation in stages 1 and 2
  // A phase ends when every live agent's estimate change in a sweep is below
  // its tolerance. The change is the norm of the difference of the agent's
  // stacked estimate vector (9 values per pose in stage 1, 6 in stage 2),
  // as distributed-mapper measures it.
  double rotation_change_tolerance = 1e-2;
  double pose_change_tolerance = 1e-2;
  // Stage 3 ends when the team cost decreases by less than this fraction in
  // a sweep and every agent's largest pose move is below refine_step_m.
  double refine_relative_decrease = 1e-7;
  double refine_step_m = 1e-4;
  int max_sweeps_per_phase = 1000;
  // In full mode stages 1 and 2 only initialise stage 3, so they stop after
  // this many sweeps even when not converged (not counted as a failure).
  int full_mode_initialisation_sweeps = 20;
  // Local Ceres solve in stage 3 (losses per constraint kind; iterations
  // per sweep are capped: an exact local solve wastes work while the
  // neighbours still move).
  SolverOptions local_solver;
  int refine_local_iterations = 10;
  // gnc-tls losses graduate across stage-3 sweeps: refine sweep k (1-based)
  // uses local_solver.gnc's surrogate at level (k - 1) / this, the same on
  // every agent since sweeps are numbered alike, and stage 3 cannot end
  // before two sweeps on TLS itself. A new round starts again at level 0.
  int gnc_sweeps_per_level = 2;
  // Over-relaxation of each stage-3 step (1 = plain block Gauss-Seidel;
  // 1.8 cut blocks_world/4robots from 1000+ sweeps to about 150).
  double refine_gamma = 1.8;
  // Full mode: a new round in which every live agent is warm (PeerStatus)
  // skips stages 1-2 and refines from the current estimates. Re-running the
  // chordal initialisation throws a refined estimate away for a DGS one,
  // which stage 3 may not bring back within its stopping rule (lunar_team
  // seed 12 in `cmap map`, whose second round starts cold: one robot's ATE
  // went from 51 % to 107 % of odometry's after a few separators were added).
  bool warm_start_rounds = true;
  // Every this many stage-3 sweeps, a coarse sweep instead of a local solve
  // (see above). 0 turns it off; 1 is not allowed (sweep 1 must be a local
  // solve). 2 and 5-pose chunks took sphere2500 (5 robots) from 300+ sweeps
  // and 5 m off the optimum to 57 sweeps and 0.3 mm (docs/BENCHMARKS.md);
  // one rigid motion per robot did not help there.
  int coarse_interval = 2;
  // The coarse motions: one per this many consecutive key indices of each
  // robot (0: one per robot, which leaves every inner constraint alone).
  int coarse_chunk_poses = 5;
  // Resend the latest state when nothing has arrived for this long, which
  // covers lost messages.
  double resend_interval_s = 0.5;
  // Drop a neighbour from ordering and termination when the transport says
  // it is dead (always) or when its status is older than this.
  double silence_timeout_s = 5.0;

  bool IsValid(std::string* why) const;
};

enum class Termination {
  kRunning,
  kConverged,      // every live agent reported convergence in the last phase
  kNoConvergence,  // a phase hit max_sweeps_per_phase
  kPeerLost,       // converged, but without one or more robots that went silent
  kFailure,        // a local solve failed; message says why
};
const char* TerminationName(Termination t);

struct AgentSummary {
  Termination termination = Termination::kRunning;
  std::string message;
  int sweeps_rotation = 0;
  int sweeps_pose = 0;
  int sweeps_refine = 0;  // including coarse sweeps
  int sweeps_coarse = 0;
  double local_cost = 0.0;  // chi2 of inner constraints + half of each separator
  std::uint64_t bytes_sent = 0;
  std::array<std::uint64_t, kNumMessageTypes> bytes_sent_by_type{};
  std::uint64_t messages_rejected = 0;  // malformed or from unknown robots
  // Estimates of a neighbour's vertices that no separator of this robot
  // touches: the neighbour holds a separator this robot lacks.
  std::uint64_t values_ignored = 0;
  std::uint32_t round = 1;
};

class Agent {
 public:
  // Fails (via `status()` of the result) when the subgraph is inconsistent:
  // a separator that does not touch this robot, names an unknown robot,
  // joins two vertices of this robot, or fails AddSeparator's checks. `transport` is not owned and must
  // outlive the agent.
  static StatusOr<std::unique_ptr<Agent>> Create(RobotSubgraph problem, AgentOptions options,
                                                 Transport* transport,
                                                 std::uint32_t incarnation = 1);

  // Handles every waiting message, then makes at most one local solve if
  // the schedule allows it, and publishes the result. `now_s` is a
  // monotonic clock in seconds, passed in so tests can run on simulated time.
  // Returns true when it did useful work (a solve or a phase transition).
  bool Step(double now_s);

  // Starts a new round from the current estimate (the graph changed, or a
  // neighbour joined or left). Also triggered by a peer's higher round.
  void StartRound();

  // Adds a separator (from matching or detection) and starts a new round.
  // Fails, with the agent unchanged, on a separator that does not join one
  // own vertex to another robot's, a non-finite pose or an information that
  // is not finite, symmetric and positive definite.
  Status AddSeparator(const PoseConstraint& separator);

  // Takes out the separator from `from` to `to` (an outlier filter changed
  // its mind; separators are identified by their directed vertex pair, as
  // the peers' topic keys them) and starts a new round. A neighbour
  // that shares no separator any more drops out of the schedule. NOT_FOUND
  // when the agent holds no such separator.
  Status RemoveSeparator(Key from, Key to);

  // Grows the robot's own graph (online mode: the part of the recording
  // played since the last call): new vertices at their initial poses
  // (T_world_pose, in the team's frame when a round has run) and inner
  // constraints among own vertices, old or new. Starts a new round. Fails,
  // with the agent unchanged, on a vertex of another robot or one it has,
  // a non-finite pose, or a constraint or attitude prior the graph refuses
  // (unknown vertex, a non-positive-definite information).
  Status Extend(const std::map<Key, Pose3>& poses, const std::vector<PoseConstraint>& inner,
                const std::vector<AttitudePrior>& priors = {});

  bool done() const { return summary_.termination != Termination::kRunning; }
  const AgentSummary& summary() const { return summary_; }
  RobotId robot() const;
  // The current estimate of this robot's poses, T_world_pose.
  const std::map<Key, Pose3>& estimate() const;
  const RobotSubgraph& problem() const;
  // What this round's refinement holds fixed of neighbours that are gone
  // (lost mid-round, or silent since the round ended: a partition, a
  // crash): the poses they last published, or those their stage-2
  // corrections give. Empty while every neighbour is live, and before stage
  // 3 (the earlier stages hold rotations and corrections, not poses). The
  // survivors' estimate is the optimum of their graph with these fixed.
  std::map<Key, Pose3> HeldPoses() const;

  ~Agent();

 private:
  struct State;
  explicit Agent(std::unique_ptr<State> state);
  std::set<RobotId> LiveSet() const;
  void HandleMessage(const Message& message);
  void StartRoundNumber(std::uint32_t round);
  void Announce();
  bool TrySchedule(const std::set<RobotId>& live);
  bool TrySolve(const std::set<RobotId>& live);
  bool TryDecide(const std::set<RobotId>& live);
  bool TryCoarse(const std::set<RobotId>& live, std::uint32_t sweep);
  bool IsCoarseSweep(std::uint32_t sweep) const;
  // local_solver's losses at refine sweep `sweep`'s GNC surrogate.
  SolverOptions RefineLosses(std::uint32_t sweep) const;
  // Whether that sweep is on TLS itself (always, without gnc-tls losses).
  bool OnTls(std::uint32_t sweep) const;
  void FinishSweep(std::uint32_t sweep, double change, double cost);
  std::map<Key, Pose3> NeighbourPoses() const;
  bool HoldsGauge() const;
  bool ComponentAnchored() const;
  Status Solve(std::uint32_t sweep, double* change, double* cost);
  void EnterPhase(Phase phase, bool converged);
  void Publish(double change, double cost);
  bool Warm() const;
  void Resend();
  void Count(const Message& message);
  std::unique_ptr<State> state_;
  AgentSummary summary_;
};

}  // namespace cmap::consensus
