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

#include <string>

#include "common/status.h"
#include "graph/initialization.h"
#include "graph/pose_graph.h"

namespace cmap {

// A robust loss on one constraint's squared error s = e^T Omega e.
struct RobustLoss {
  enum class Type { kNone, kHuber, kCauchy };
  Type type = Type::kNone;
  double scale = 1.0;  // Huber's b or Cauchy's c, in units of the whitened error

  // Parses "none", "huber:1.5", "cauchy:2" (scale > 0; the scale defaults to 1).
  static StatusOr<RobustLoss> Parse(const std::string& text);
  std::string ToString() const;
};

// Ceres' rho(s) of `loss` at a constraint's chi2 s (its squared whitened
// error): s for none; Huber s <= b^2 ? s : 2 b sqrt(s) - b^2; Cauchy
// c^2 log(1 + s / c^2). The solver minimises half the sum of these.
double RobustCost(const RobustLoss& loss, double s);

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

  // For one whole-graph solve (cmap solve, cmap bench solve): stops at a
  // relative cost change of 1e-6, which leaves the pgo3d benchmarks within
  // 1e-6 of their optimal chi2 (docs/BENCHMARKS.md) and saves the last few
  // iterations, each a full factorisation.
  static SolverOptions Centralised();

  // Applies one loss to every constraint kind.
  void SetLoss(const RobustLoss& loss);
  const RobustLoss& LossFor(ConstraintKind kind) const;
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

// Optimises the non-fixed poses and the landmarks of `graph` in place. On
// kFailure the graph keeps the poses it had on entry. `graph` must not be null.
SolverSummary SolvePoseGraph(const SolverOptions& options, PoseGraph* graph);

}  // namespace cmap
