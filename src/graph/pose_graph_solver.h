// The centralised pose-graph solver: Levenberg-Marquardt in Ceres over
// translation + EigenQuaternionManifold parameter blocks, sparse normal
// Cholesky on SuiteSparse, with g2o's EdgeSE3 error (se3_error.h; its
// analytic Jacobians in se3_cost.h) so the reported chi2 matches the g2o tool.
//
// The gauge is held by the graph's fixed poses or its absolute constraints;
// a connected component with neither gets its lowest-key pose fixed. The
// distributed solver reuses this for each robot's local problem, holding its
// neighbours' separator poses as fixed vertices.
#pragma once

#include <limits>
#include <string>

#include "common/status.h"
#include "graph/initialization.h"
#include "graph/pose_graph.h"

namespace cmap {

// A robust loss on one constraint's squared error s = e^T Omega e.
struct RobustLoss {
  // kGncTls is truncated least squares, min(s, c^2): a constraint whose chi2
  // passes c^2 costs c^2 and pulls on nothing. Being non-convex, it is
  // reached by graduated non-convexity (Yang, Antonante, Tzoumas, Carlone,
  // RA-L 2020, eq. 14): a sequence of surrogates rho_mu, close to convex for
  // small mu and tending to TLS as mu grows, each solve starting where the
  // last one ended (GncSchedule).
  enum class Type { kNone, kHuber, kCauchy, kGncTls };
  Type type = Type::kNone;
  double scale = 1.0;  // Huber's b, Cauchy's c or TLS's c, in units of the whitened error
  // kGncTls only: the surrogate's mu; infinity is TLS itself.
  double mu = std::numeric_limits<double>::infinity();

  // Parses "none", "huber:1.5", "cauchy:2", "gnc-tls:4.1" (scale > 0; the
  // scale defaults to 1). For gnc-tls, scale^2 is the chi2 past which a
  // constraint counts as an outlier (e.g. 4.1 for chi2_6 at p = 0.99).
  static StatusOr<RobustLoss> Parse(const std::string& text);
  std::string ToString() const;
};

// Ceres' rho(s) of `loss` at a constraint's chi2 s (its squared whitened
// error): s for none; Huber s <= b^2 ? s : 2 b sqrt(s) - b^2; Cauchy
// c^2 log(1 + s / c^2); gnc-tls at mu = inf min(s, c^2), at a finite mu s
// below mu/(mu+1) c^2, c^2 above (mu+1)/mu c^2, and 2 c sqrt(mu (mu+1) s) -
// mu (c^2 + s) between. The solver minimises half the sum of these.
double RobustCost(const RobustLoss& loss, double s);

// rho'(s): the weight the loss gives a constraint's information at chi2 s in
// an iteratively reweighted view of the solve (1 for none; for gnc-tls the
// GNC weight update of eq. 14, 0 for an outlier).
double RobustWeight(const RobustLoss& loss, double s);

// The surrogates GNC walks through for gnc-tls losses: mu = mu_initial,
// mu_initial * mu_factor, ... while mu <= mu_final, then TLS itself.
// mu_initial 0.01 and mu_factor 1.4 are dpgo's; at mu_final = 100 the
// surrogate differs from TLS only for chi2 within 1 % of c^2.
struct GncSchedule {
  double mu_initial = 0.01;
  double mu_factor = 1.4;
  double mu_final = 100.0;

  int Levels() const;  // how many surrogates precede TLS
  // The surrogate's mu at `level` (0-based); infinity from Levels() on.
  double Mu(int level) const;
  bool IsValid(std::string* why) const;
};

enum class InitialGuess {
  kFile,      // the vertices as given
  kOdometry,  // chain odometry from the anchored poses
  kChordal,   // chordal relaxation (initialization.h); least squares, so an
              // outlier spoils it: with outliers prefer kOdometry + a robust loss
};
StatusOr<InitialGuess> ParseInitialGuess(const std::string& text);

struct SolverOptions {
  InitialGuess initial_guess = InitialGuess::kChordal;
  ChordalWeights chordal_weights = ChordalWeights::kInformation;
  RobustLoss odometry_loss;
  RobustLoss loop_closure_loss;
  RobustLoss separator_loss;
  RobustLoss absolute_loss;
  int max_iterations = 100;
  // LM's first radius; lambda starts at its inverse. Large because the
  // chordal guess is near the optimum: Ceres' default 1e4 damps the long,
  // weakly curved modes of big loops and costs 3-4x the iterations.
  double initial_trust_region_radius = 1e8;
  // Relative cost change that ends the solve. Tight by default because the
  // distributed refinement (consensus/) compares successive local solves;
  // Centralised() loosens it.
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  // Lets the cost rise for a few steps. On parking-garage (slow, curved
  // valley) it halves the LM iterations; Ceres still returns the best point.
  bool nonmonotonic_steps = true;
  int num_threads = 1;
  bool log_progress = false;  // Ceres' per-iteration log to stdout
  // gnc-tls losses at mu = inf: with `graduate`, SolvePoseGraph reaches TLS
  // through `gnc`'s surrogates, one solve each; without, it solves TLS from
  // the start (what the distributed refinement's local solves need: they
  // graduate across sweeps instead, consensus/agent.h).
  GncSchedule gnc;
  bool graduate = true;

  // For one whole-graph solve (cmap solve, cmap bench solve): stops at a
  // relative cost change of 1e-6, which leaves the pgo3d benchmarks within
  // 1e-6 of their optimal chi2 (docs/BENCHMARKS.md) and saves the last few
  // iterations, each a full factorisation.
  static SolverOptions Centralised();

  // Applies one loss to every constraint kind.
  void SetLoss(const RobustLoss& loss);
  const RobustLoss& LossFor(ConstraintKind kind) const;
  bool UsesGnc() const;  // any loss is gnc-tls
  // A copy whose gnc-tls losses are at surrogate `mu`.
  SolverOptions WithGncMu(double mu) const;
  bool IsValid(std::string* why) const;
};

// The objective a solve with `options`' losses minimises, doubled (so that
// with no loss it is GraphChi2): sum over pose constraints of
// RobustCost(options.LossFor(kind), chi2), plus landmark constraints and
// attitude priors as least squares. What "the same objective" means when a
// distributed robust solve is compared with the centralised one.
double GraphRobustCost(const PoseGraph& graph, const SolverOptions& options);

enum class SolverTermination {
  kConverged,      // a Ceres tolerance was met
  kNoConvergence,  // the iteration cap was hit
  kFailure,        // invalid options, failed initialisation, or a numerical failure
};
const char* SolverTerminationName(SolverTermination t);

struct SolverSummary {
  SolverTermination termination = SolverTermination::kFailure;
  std::string message;
  double input_chi2 = 0.0;    // at the poses the graph held on entry
  double initial_chi2 = 0.0;  // after the initial guess, where LM starts
  double final_chi2 = 0.0;
  int iterations = 0;
  double initialization_seconds = 0.0;
  double seconds = 0.0;  // total, initialisation included
  int anchored_components = 0;  // components the solver had to fix a pose in

  bool ok() const { return termination != SolverTermination::kFailure; }
};

// Optimises the non-fixed poses and the landmarks of `graph` in place: the
// initial guess, then Levenberg-Marquardt; with gnc-tls losses at mu = inf
// and `graduate`, one LM solve per GncSchedule level and a last one on TLS
// (iterations summed). On kFailure the graph keeps the poses it had on entry. `graph` must not be null.
SolverSummary SolvePoseGraph(const SolverOptions& options, PoseGraph* graph);

}  // namespace cmap
