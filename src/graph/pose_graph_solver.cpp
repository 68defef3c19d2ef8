#include "graph/pose_graph_solver.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <chrono>
#include <unordered_map>
#include <vector>

#include "graph/chi2.h"
#include "graph/se3_cost.h"

namespace cmap {
namespace {

class LandmarkCost {
 public:
  LandmarkCost(const LandmarkConstraint& c)
      : measured_(c.landmark_in_pose), sqrt_information_(c.information.llt().matrixU()) {}
  template <typename T>
  bool operator()(const T* t, const T* q, const T* l, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_w(t), l_w(l);
    const Eigen::Map<const Eigen::Quaternion<T>> q_w(q);
    const Eigen::Matrix<T, 3, 1> e = q_w.conjugate() * (l_w - t_w) - measured_.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

 private:
  Eigen::Vector3d measured_;
  Eigen::Matrix3d sqrt_information_;
};

// A gauge anchor's quaternion when the graph has attitude priors: only its
// tilt moves, q <- Exp([d0, d1, 0]) q (rotations about the world's x and y
// axes), so heading stays fixed with the position.
struct TiltOnly {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const T angle_axis[3] = {delta[0], delta[1], T(0)};
    T dq[4];  // w, x, y, z
    ceres::AngleAxisToQuaternion(angle_axis, dq);
    const Eigen::Quaternion<T> d(dq[0], dq[1], dq[2], dq[3]);
    Eigen::Map<const Eigen::Quaternion<T>> q(x);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = d * q;
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    Eigen::Map<const Eigen::Quaternion<T>> qy(y), qx(x);
    const Eigen::Quaternion<T> d = qy * qx.conjugate();
    const T dq[4] = {d.w(), d.x(), d.y(), d.z()};
    T angle_axis[3];
    ceres::QuaternionToAngleAxis(dq, angle_axis);
    y_minus_x[0] = angle_axis[0];
    y_minus_x[1] = angle_axis[1];
    return true;
  }
};

// AttitudePrior's error (pose_graph.h) on the pose's quaternion block.
class AttitudePriorCost {
 public:
  explicit AttitudePriorCost(const AttitudePrior& prior)
      : up_in_pose_(prior.up_in_pose), sqrt_information_(std::sqrt(prior.information)) {}
  template <typename T>
  bool operator()(const T* q, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_w(q);
    const Eigen::Matrix<T, 3, 1> up_estimated = q_w.conjugate() * Eigen::Matrix<T, 3, 1>::UnitZ();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = T(sqrt_information_) * up_in_pose_.cast<T>().cross(up_estimated);
    return true;
  }

 private:
  Eigen::Vector3d up_in_pose_;
  double sqrt_information_;
};

// rho(s), rho'(s), rho''(s) of the GNC-TLS surrogate at mu (RobustCost's
// formula), in Ceres' LossFunction layout. rho' = 0 past the upper bound is
// allowed: Ceres' TukeyLoss does the same.
void GncTlsTerms(double c2, double mu, double s, double rho[3]) {
  const bool tls = std::isinf(mu);
  const double lower = tls ? c2 : mu / (mu + 1.0) * c2;
  const double upper = tls ? c2 : (mu + 1.0) / mu * c2;
  if (s <= lower) {
    rho[0] = s, rho[1] = 1.0, rho[2] = 0.0;
  } else if (s >= upper) {
    rho[0] = c2, rho[1] = 0.0, rho[2] = 0.0;
  } else {
    const double k = std::sqrt(c2 * mu * (mu + 1.0)), r = std::sqrt(s);
    rho[0] = 2.0 * k * r - mu * (c2 + s);
    rho[1] = k / r - mu;
    rho[2] = -0.5 * k / (s * r);
  }
}

class GncTlsLoss : public ceres::LossFunction {
 public:
  GncTlsLoss(double c, double mu) : c2_(c * c), mu_(mu) {}
  void Evaluate(double s, double rho[3]) const override { GncTlsTerms(c2_, mu_, s, rho); }

 private:
  double c2_, mu_;
};

ceres::LossFunction* MakeLoss(const RobustLoss& loss) {
  switch (loss.type) {
    case RobustLoss::Type::kNone: return nullptr;
    case RobustLoss::Type::kHuber: return new ceres::HuberLoss(loss.scale);
    case RobustLoss::Type::kCauchy: return new ceres::CauchyLoss(loss.scale);
    case RobustLoss::Type::kGncTls: return new GncTlsLoss(loss.scale, loss.mu);
  }
  return nullptr;
}

// Parameter storage: Ceres optimises these arrays, then they go back into
// the graph. Quaternions are in Eigen's (x, y, z, w) order.
struct Parameters {
  std::unordered_map<Key, std::array<double, 3>> t;
  std::unordered_map<Key, std::array<double, 4>> q;
  std::unordered_map<Key, std::array<double, 3>> landmarks;
};

// The problem's manifolds, owned by it (Problem::Options default ownership).
struct Manifolds {
  ceres::Manifold* quaternion = nullptr;  // each made when first needed
  ceres::Manifold* tilt_only = nullptr;
};

void AddPoseBlock(const PoseGraph& graph, Key key, Parameters* p, ceres::Problem* problem,
                  Manifolds* manifolds) {
  if (p->t.count(key)) return;
  const Pose3& T = graph.pose(key);
  p->t[key] = {T.translation.x(), T.translation.y(), T.translation.z()};
  p->q[key] = {T.rotation.x(), T.rotation.y(), T.rotation.z(), T.rotation.w()};
  const bool levelled_anchor = graph.IsGaugeAnchor(key) && !graph.attitude_priors().empty();
  if (levelled_anchor && manifolds->tilt_only == nullptr)
    manifolds->tilt_only = new ceres::AutoDiffManifold<TiltOnly, 4, 2>;
  if (!levelled_anchor && manifolds->quaternion == nullptr)
    manifolds->quaternion = new ceres::EigenQuaternionManifold;
  problem->AddParameterBlock(p->t[key].data(), 3);
  problem->AddParameterBlock(p->q[key].data(), 4,
                             levelled_anchor ? manifolds->tilt_only : manifolds->quaternion);
  if (graph.IsFixed(key)) {
    problem->SetParameterBlockConstant(p->t[key].data());
    if (!levelled_anchor) problem->SetParameterBlockConstant(p->q[key].data());
  }
}

void BuildProblem(const SolverOptions& options, const PoseGraph& graph, Parameters* p,
                  ceres::Problem* problem) {
  Manifolds manifolds;
  Manifolds* manifold = &manifolds;
  for (const auto& c : graph.constraints()) {
    AddPoseBlock(graph, c.to, p, problem, manifold);
    ceres::LossFunction* loss = MakeLoss(options.LossFor(c.kind));
    if (c.from == kEnuBaseKey) {
      auto* cost = new AbsolutePoseCost(c.T_from_to, c.information);
      problem->AddResidualBlock(cost, loss, p->t[c.to].data(), p->q[c.to].data());
      continue;
    }
    AddPoseBlock(graph, c.from, p, problem, manifold);
    auto* cost = new RelativePoseCost(c.T_from_to, c.information);
    problem->AddResidualBlock(cost, loss, p->t[c.from].data(), p->q[c.from].data(),
                              p->t[c.to].data(), p->q[c.to].data());
  }
  for (const auto& lc : graph.landmark_constraints()) {
    AddPoseBlock(graph, lc.pose, p, problem, manifold);
    if (!p->landmarks.count(lc.landmark)) {
      const Eigen::Vector3d& l = graph.landmarks().at(lc.landmark);
      p->landmarks[lc.landmark] = {l.x(), l.y(), l.z()};
    }
    auto* cost = new ceres::AutoDiffCostFunction<LandmarkCost, 3, 3, 4, 3>(new LandmarkCost(lc));
    problem->AddResidualBlock(cost, nullptr, p->t[lc.pose].data(), p->q[lc.pose].data(),
                              p->landmarks[lc.landmark].data());
  }
  for (const AttitudePrior& prior : graph.attitude_priors()) {
    AddPoseBlock(graph, prior.pose, p, problem, manifold);
    auto* cost = new ceres::AutoDiffCostFunction<AttitudePriorCost, 3, 4>(new AttitudePriorCost(prior));
    problem->AddResidualBlock(cost, nullptr, p->q[prior.pose].data());
  }
  if (problem->NumParameterBlocks() > 0 && graph.fixed().empty() && !graph.HasAbsoluteConstraints()) {
    // Unreachable after AnchorComponents; kept so a landmark-only graph still has a gauge.
    const Key first = graph.poses().begin()->first;
    if (p->t.count(first)) {
      problem->SetParameterBlockConstant(p->t[first].data());
      problem->SetParameterBlockConstant(p->q[first].data());
    }
  }
}

Status WriteBack(const Parameters& p, PoseGraph* graph) {
  for (const auto& [key, t] : p.t) {
    const auto& q = p.q.at(key);
    CMAP_RETURN_IF_ERROR(graph->SetPose(
        key, Pose3(Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized(),
                   Eigen::Vector3d(t[0], t[1], t[2]))));
  }
  return Status::Ok();
}

Status Initialize(const SolverOptions& options, PoseGraph* graph) {
  switch (options.initial_guess) {
    case InitialGuess::kFile: return Status::Ok();
    case InitialGuess::kOdometry: return InitializeByOdometry(graph);
    case InitialGuess::kChordal: return InitializeChordal(graph, options.chordal_weights);
  }
  return Status::Ok();
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

StatusOr<RobustLoss> RobustLoss::Parse(const std::string& text) {
  RobustLoss loss;
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  if (name == "none" || name.empty()) return loss;
  if (name == "huber") {
    loss.type = Type::kHuber;
  } else if (name == "cauchy") {
    loss.type = Type::kCauchy;
  } else if (name == "gnc-tls") {
    loss.type = Type::kGncTls;
  } else {
    return InvalidArgument(
        fmt::format("unknown robust loss '{}' (none, huber:B, cauchy:C, gnc-tls:C)", text));
  }
  if (colon != std::string::npos) {
    try {
      size_t used = 0;
      loss.scale = std::stod(text.substr(colon + 1), &used);
      if (used != text.size() - colon - 1) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      return InvalidArgument(fmt::format("robust loss '{}': bad scale", text));
    }
  }
  if (!(loss.scale > 0.0)) return InvalidArgument(fmt::format("robust loss '{}': scale must be > 0", text));
  return loss;
}

std::string RobustLoss::ToString() const {
  switch (type) {
    case Type::kNone: return "none";
    case Type::kHuber: return fmt::format("huber:{}", scale);
    case Type::kCauchy: return fmt::format("cauchy:{}", scale);
    case Type::kGncTls: return fmt::format("gnc-tls:{}", scale);
  }
  return "none";
}

StatusOr<InitialGuess> ParseInitialGuess(const std::string& text) {
  if (text == "file") return InitialGuess::kFile;
  if (text == "odometry") return InitialGuess::kOdometry;
  if (text == "chordal") return InitialGuess::kChordal;
  return InvalidArgument(fmt::format("unknown initialisation '{}' (chordal, odometry, file)", text));
}

SolverOptions SolverOptions::Centralised() {
  SolverOptions options;
  options.function_tolerance = 1e-6;
  return options;
}

double RobustCost(const RobustLoss& loss, double s) {
  switch (loss.type) {
    case RobustLoss::Type::kNone: return s;
    case RobustLoss::Type::kHuber: {
      const double b2 = loss.scale * loss.scale;
      return s <= b2 ? s : 2.0 * loss.scale * std::sqrt(s) - b2;
    }
    case RobustLoss::Type::kCauchy: {
      const double c2 = loss.scale * loss.scale;
      return c2 * std::log1p(s / c2);
    }
    case RobustLoss::Type::kGncTls: {
      double rho[3];
      GncTlsTerms(loss.scale * loss.scale, loss.mu, s, rho);
      return rho[0];
    }
  }
  return s;
}

double RobustWeight(const RobustLoss& loss, double s) {
  const double b2 = loss.scale * loss.scale;
  switch (loss.type) {
    case RobustLoss::Type::kNone: return 1.0;
    case RobustLoss::Type::kHuber: return s <= b2 ? 1.0 : std::sqrt(b2 / s);
    case RobustLoss::Type::kCauchy: return 1.0 / (1.0 + s / b2);
    case RobustLoss::Type::kGncTls: {
      double rho[3];
      GncTlsTerms(b2, loss.mu, s, rho);
      return rho[1];
    }
  }
  return 1.0;
}

int GncSchedule::Levels() const {
  int levels = 0;
  // The slack keeps mu_final itself a level despite rounding in the products.
  for (double mu = mu_initial; mu <= mu_final * (1.0 + 1e-12) && levels <= 10000; mu *= mu_factor) ++levels;
  return levels;
}

double GncSchedule::Mu(int level) const {
  if (level >= Levels()) return std::numeric_limits<double>::infinity();
  return mu_initial * std::pow(mu_factor, level);
}

bool GncSchedule::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(mu_initial > 0.0 && std::isfinite(mu_initial))) return fail("gnc mu_initial must be > 0");
  if (!(mu_factor > 1.0 && std::isfinite(mu_factor))) return fail("gnc mu_factor must be > 1");
  if (!(mu_final >= mu_initial && std::isfinite(mu_final))) return fail("gnc mu_final must be >= mu_initial");
  if (Levels() > 1000) return fail("gnc schedule has over 1000 levels");
  return true;
}

double GraphRobustCost(const PoseGraph& graph, const SolverOptions& options) {
  PoseGraph rest;  // landmark constraints and attitude priors, least squares
  for (const auto& [key, pose] : graph.poses()) (void)rest.AddPose(key, pose);
  for (const auto& [key, landmark] : graph.landmarks()) (void)rest.AddLandmark(key, landmark);
  for (const auto& lc : graph.landmark_constraints()) (void)rest.AddLandmarkConstraint(lc);
  for (const auto& prior : graph.attitude_priors()) (void)rest.AddAttitudePrior(prior);
  double cost = GraphChi2(rest);
  const Pose3 identity;
  for (const auto& c : graph.constraints()) {
    const Pose3& from = c.from == kEnuBaseKey ? identity : graph.pose(c.from);
    cost += RobustCost(options.LossFor(c.kind), ConstraintChi2(c, from, graph.pose(c.to)));
  }
  return cost;
}

void SolverOptions::SetLoss(const RobustLoss& loss) {
  odometry_loss = loop_closure_loss = separator_loss = absolute_loss = loss;
}

bool SolverOptions::UsesGnc() const {
  for (const RobustLoss* l : {&odometry_loss, &loop_closure_loss, &separator_loss, &absolute_loss})
    if (l->type == RobustLoss::Type::kGncTls) return true;
  return false;
}

SolverOptions SolverOptions::WithGncMu(double mu) const {
  SolverOptions at = *this;
  for (RobustLoss* l : {&at.odometry_loss, &at.loop_closure_loss, &at.separator_loss, &at.absolute_loss})
    if (l->type == RobustLoss::Type::kGncTls) l->mu = mu;
  return at;
}

const RobustLoss& SolverOptions::LossFor(ConstraintKind kind) const {
  switch (kind) {
    case ConstraintKind::kOdometry: return odometry_loss;
    case ConstraintKind::kLoopClosure: return loop_closure_loss;
    case ConstraintKind::kSeparator: return separator_loss;
    case ConstraintKind::kAbsolute: return absolute_loss;
  }
  return odometry_loss;
}

bool SolverOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(initial_trust_region_radius > 0)) return fail("initial_trust_region_radius must be > 0");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (!(function_tolerance >= 0 && gradient_tolerance >= 0 && parameter_tolerance >= 0)) {
    return fail("tolerances must be >= 0");
  }
  for (const RobustLoss* l : {&odometry_loss, &loop_closure_loss, &separator_loss, &absolute_loss}) {
    if (!(l->scale > 0.0)) return fail("robust loss scale must be > 0");
    if (!(l->mu > 0.0)) return fail("gnc-tls mu must be > 0");
  }
  return !UsesGnc() || gnc.IsValid(why);
}

const char* SolverTerminationName(SolverTermination t) {
  switch (t) {
    case SolverTermination::kConverged: return "CONVERGED";
    case SolverTermination::kNoConvergence: return "NO_CONVERGENCE";
    case SolverTermination::kFailure: return "FAILURE";
  }
  return "UNKNOWN";
}

namespace {

ceres::Solver::Options CeresOptions(const SolverOptions& options) {
  ceres::Solver::Options ceres_options;
  ceres_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  ceres_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  ceres_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  ceres_options.max_num_iterations = options.max_iterations;
  ceres_options.initial_trust_region_radius = options.initial_trust_region_radius;
  ceres_options.function_tolerance = options.function_tolerance;
  ceres_options.use_nonmonotonic_steps = options.nonmonotonic_steps;
  ceres_options.gradient_tolerance = options.gradient_tolerance;
  ceres_options.parameter_tolerance = options.parameter_tolerance;
  ceres_options.num_threads = options.num_threads;
  ceres_options.minimizer_progress_to_stdout = options.log_progress;
  ceres_options.logging_type = options.log_progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  return ceres_options;
}

// One Levenberg-Marquardt solve of `graph` with `options`' losses, written
// back into it. On an error the graph may hold a partial write-back; the
// caller restores it.
Status RunCeres(const SolverOptions& options, PoseGraph* graph, ceres::Solver::Summary* ceres_summary,
                bool* empty) {
  Parameters parameters;
  ceres::Problem problem;
  BuildProblem(options, *graph, &parameters, &problem);
  *empty = problem.NumResidualBlocks() == 0;
  if (*empty) return Status::Ok();
  ceres::Solve(CeresOptions(options), &problem, ceres_summary);
  if (!ceres_summary->IsSolutionUsable()) return Internal("ceres: " + ceres_summary->message);
  if (Status s = WriteBack(parameters, graph); !s.ok()) return Internal("result rejected: " + s.message());
  for (const auto& [key, l] : parameters.landmarks) {
    if (Status s = graph->SetLandmark(key, Eigen::Vector3d(l[0], l[1], l[2])); !s.ok())
      return Internal("result rejected: " + s.message());
  }
  return Status::Ok();
}

// How many LM solves SolvePoseGraph makes, and with which losses: one, or
// one per GNC surrogate and a last on TLS.
std::vector<SolverOptions> SolveSequence(const SolverOptions& options) {
  bool tls = false;
  for (ConstraintKind kind : {ConstraintKind::kOdometry, ConstraintKind::kLoopClosure,
                              ConstraintKind::kSeparator, ConstraintKind::kAbsolute}) {
    const RobustLoss& l = options.LossFor(kind);
    tls |= l.type == RobustLoss::Type::kGncTls && std::isinf(l.mu);
  }
  if (!options.graduate || !tls) return {options};
  std::vector<SolverOptions> sequence;
  for (int level = 0; level <= options.gnc.Levels(); ++level)
    sequence.push_back(options.WithGncMu(options.gnc.Mu(level)));
  return sequence;
}

}  // namespace

SolverSummary SolvePoseGraph(const SolverOptions& options, PoseGraph* graph) {
  const auto start = std::chrono::steady_clock::now();
  SolverSummary summary;
  std::string why;
  if (!options.IsValid(&why)) {
    summary.message = "invalid solver options: " + why;
    return summary;
  }
  const PoseGraph on_entry = *graph;
  summary.input_chi2 = GraphChi2(*graph);
  summary.anchored_components = static_cast<int>(AnchorComponents(graph).size());
  if (Status s = Initialize(options, graph); !s.ok()) {
    *graph = on_entry;
    summary.message = "initialisation failed: " + s.message();
    return summary;
  }
  summary.initialization_seconds = Seconds(start);
  summary.initial_chi2 = GraphChi2(*graph);

  ceres::Solver::Summary ceres_summary;
  bool empty = true;
  for (const SolverOptions& step : SolveSequence(options)) {
    if (Status s = RunCeres(step, graph, &ceres_summary, &empty); !s.ok()) {
      *graph = on_entry;
      summary.message = s.message();
      return summary;
    }
    summary.iterations += static_cast<int>(ceres_summary.iterations.size());
  }
  summary.final_chi2 = GraphChi2(*graph);
  summary.termination = ceres_summary.termination_type == ceres::NO_CONVERGENCE
                            ? SolverTermination::kNoConvergence
                            : SolverTermination::kConverged;
  summary.message = empty ? "empty problem" : ceres_summary.message;
  summary.seconds = Seconds(start);
  return summary;
}

}  // namespace cmap
