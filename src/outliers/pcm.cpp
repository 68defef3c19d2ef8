#include "outliers/pcm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "outliers/chi2_quantile.h"
#include "outliers/consistency.h"

namespace cmap::outliers {
namespace {

// A measurement in canonical form: T_ai_bk from robot a's vertex to robot b's.
struct Canonical {
  int input = 0;  // index into the caller's list
  Key i = 0;      // robot a's vertex
  Key k = 0;      // robot b's vertex
  RelativePose z;
};

auto SortKey(const Canonical& c) {
  const auto& t = c.z.T_from_to.translation;
  const auto& q = c.z.T_from_to.rotation;
  return std::make_tuple(c.i, c.k, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
}

// Step 2 for one measurement: its canonical form, or the verdict refusing it.
// `flip` says whether the measurement runs from b to a.
Verdict Canonicalise(const PoseConstraint& c, bool flip, const OdometryChain& a,
                     const OdometryChain& b, Canonical* out, std::string* detail) {
  out->i = flip ? c.to : c.from;
  out->k = flip ? c.from : c.to;
  if (!a.Has(out->i) || !b.Has(out->k)) {
    *detail = fmt::format("vertex {} is not in its robot's graph", KeyToString(a.Has(out->i) ? out->k : out->i));
    return Verdict::kUnknownVertex;
  }
  if (!c.T_from_to.IsValid(1e-6)) {
    *detail = "pose is not finite or its quaternion is not unit";
    return Verdict::kInvalidPose;
  }
  auto covariance = TangentCovariance(c.information);
  if (!covariance.ok()) {
    *detail = covariance.status().message();
    return Verdict::kInvalidCovariance;
  }
  RelativePose z{c.T_from_to, *covariance};
  out->z = flip ? Inverse(z) : z;
  return Verdict::kKept;
}

// Step 3: the consistency graph over the valid measurements (canonical order).
Adjacency ConsistencyGraph(const std::vector<Canonical>& m, const OdometryChain& a,
                           const OdometryChain& b, double threshold, PcmResult* result,
                           std::vector<int>* segment_failures) {
  const size_t n = m.size();
  Adjacency adj(n, std::vector<bool>(n, false));
  for (size_t p = 0; p < n; ++p) {
    for (size_t q = p + 1; q < n; ++q) {
      auto T_bk_bl = b.Between(m[p].k, m[q].k);
      auto T_aj_ai = a.Between(m[q].i, m[p].i);
      if (!T_bk_bl.ok() || !T_aj_ai.ok()) {
        ++(*segment_failures)[p];
        ++(*segment_failures)[q];
        continue;
      }
      ++result->pairs_tested;
      auto cycle = EvaluateCycle(m[p].z, *T_bk_bl, m[q].z, *T_aj_ai);
      if (cycle.ok() && cycle->mahalanobis2 < threshold) {
        adj[p][q] = adj[q][p] = true;
        ++result->pairs_consistent;
      }
    }
  }
  return adj;
}

StatusOr<PcmResult> Run(RobotId robot_a, const OdometryChain& a, RobotId robot_b,
                        const OdometryChain& b, const std::vector<PoseConstraint>& input,
                        const std::vector<bool>& flip, const std::vector<Verdict>& pre,
                        const PcmOptions& options) {
  CMAP_RETURN_IF_ERROR(options.Validate());
  PcmResult result;
  result.robot_a = robot_a;
  result.robot_b = robot_b;
  result.threshold = *Chi2Quantile(options.probability, 6);
  std::vector<Canonical> valid;
  std::vector<MeasurementVerdict> refused;
  for (size_t n = 0; n < input.size(); ++n) {
    Canonical c;
    c.input = static_cast<int>(n);
    std::string detail;
    Verdict v = pre[n];
    if (v == Verdict::kKept) v = Canonicalise(input[n], flip[n], a, b, &c, &detail);
    if (v == Verdict::kKept) {
      valid.push_back(c);
    } else {
      refused.push_back({input[n], v, 0, detail.empty() ? VerdictName(v) : detail});
    }
  }
  std::stable_sort(valid.begin(), valid.end(),
                   [](const Canonical& x, const Canonical& y) { return SortKey(x) < SortKey(y); });
  std::vector<int> segment_failures(valid.size(), 0);
  const Adjacency adj = ConsistencyGraph(valid, a, b, result.threshold, &result, &segment_failures);
  const CliqueResult clique = MaximumClique(adj, options.clique);
  result.exact = clique.exact;
  result.branch_nodes = clique.branch_nodes;
  std::vector<bool> in_clique(valid.size(), false);
  for (int m : clique.members) in_clique[m] = true;
  for (size_t p = 0; p < valid.size(); ++p) {
    MeasurementVerdict v{input[valid[p].input], Verdict::kKept, 0, ""};
    for (size_t q = 0; q < valid.size(); ++q) v.consistent_with += (q != p && adj[p][q]) ? 1 : 0;
    // A measurement no other one could be tested against (its vertex lies on
    // another piece of a broken chain) cannot be checked, so it is not kept.
    const bool untestable = valid.size() > 1 && segment_failures[p] == static_cast<int>(valid.size()) - 1;
    if (untestable) {
      v.verdict = Verdict::kNoSegment;
      v.detail = "no odometry path to any other measurement's vertices";
    } else if (!in_clique[p]) {
      v.verdict = Verdict::kInconsistent;
    }
    result.verdicts.push_back(v);
  }
  for (auto& v : refused) result.verdicts.push_back(std::move(v));
  for (const auto& v : result.verdicts) {
    if (v.verdict == Verdict::kKept) ++result.kept;
    else if (v.verdict == Verdict::kInconsistent) ++result.inconsistent;
    else ++result.invalid;
  }
  return result;
}

}  // namespace

Status PcmOptions::Validate() const {
  if (!(probability > 0.0 && probability < 1.0)) {
    return InvalidArgument(fmt::format("outliers.pcm.probability {} is not in (0, 1)", probability));
  }
  if (clique.exact_max_vertices < 0) return InvalidArgument("outliers.pcm.exact_max_vertices < 0");
  if (clique.max_branch_nodes < 0) return InvalidArgument("outliers.pcm.max_branch_nodes < 0");
  return Status::Ok();
}

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kKept: return "kept";
    case Verdict::kInconsistent: return "inconsistent";
    case Verdict::kInvalidCovariance: return "invalid_covariance";
    case Verdict::kInvalidPose: return "invalid_pose";
    case Verdict::kUnknownVertex: return "unknown_vertex";
    case Verdict::kNoSegment: return "no_segment";
    case Verdict::kWrongRobots: return "wrong_robots";
  }
  return "unknown";
}

std::vector<PoseConstraint> PcmResult::Kept() const {
  std::vector<PoseConstraint> kept;
  for (const auto& v : verdicts) if (v.verdict == Verdict::kKept) kept.push_back(v.measurement);
  return kept;
}

std::vector<const MeasurementVerdict*> PcmResult::Rejected() const {
  std::vector<const MeasurementVerdict*> rejected;
  for (const auto& v : verdicts) if (v.verdict != Verdict::kKept) rejected.push_back(&v);
  return rejected;
}

StatusOr<PcmResult> SeparatorConsistency(RobotId robot_a, const OdometryChain& a, RobotId robot_b,
                                         const OdometryChain& b,
                                         const std::vector<PoseConstraint>& separators,
                                         const PcmOptions& options) {
  if (robot_a == robot_b) return InvalidArgument("separator PCM needs two different robots");
  if (robot_a > robot_b) return SeparatorConsistency(robot_b, b, robot_a, a, separators, options);
  std::vector<bool> flip(separators.size(), false);
  std::vector<Verdict> pre(separators.size(), Verdict::kKept);
  for (size_t n = 0; n < separators.size(); ++n) {
    const auto from = KeyRobot(separators[n].from), to = KeyRobot(separators[n].to);
    if (from == robot_a && to == robot_b) continue;
    if (from == robot_b && to == robot_a) flip[n] = true;
    else pre[n] = Verdict::kWrongRobots;
  }
  return Run(robot_a, a, robot_b, b, separators, flip, pre, options);
}

StatusOr<PcmResult> LoopClosureConsistency(RobotId robot, const PoseGraph& inner,
                                           const PcmOptions& options) {
  auto chain = OdometryChain::Build(inner, options.segment_poses);
  if (!chain.ok()) return chain.status();
  std::vector<PoseConstraint> closures;
  for (const auto& c : inner.constraints())
    if (c.kind == ConstraintKind::kLoopClosure) closures.push_back(c);
  std::vector<bool> flip(closures.size(), false);
  for (size_t n = 0; n < closures.size(); ++n) flip[n] = closures[n].from > closures[n].to;
  const std::vector<Verdict> pre(closures.size(), Verdict::kKept);
  return Run(robot, *chain, robot, *chain, closures, flip, pre, options);
}

bool SameMeasurement(const PoseConstraint& a, const PoseConstraint& b) {
  return a.from == b.from && a.to == b.to && a.T_from_to.translation == b.T_from_to.translation &&
         a.T_from_to.rotation.coeffs() == b.T_from_to.rotation.coeffs() && a.information == b.information;
}

bool IsRejected(const PcmResult& result, const PoseConstraint& c) {
  return std::any_of(result.verdicts.begin(), result.verdicts.end(), [&](const MeasurementVerdict& v) {
    return v.verdict != Verdict::kKept && SameMeasurement(v.measurement, c);
  });
}

PoseGraph WithoutRejected(const PoseGraph& inner, const PcmResult& result) {
  auto is_rejected = [&](const PoseConstraint& c) { return IsRejected(result, c); };
  PoseGraph out;
  for (const auto& [k, p] : inner.poses()) (void)out.AddPose(k, p);
  for (const auto& [k, l] : inner.landmarks()) (void)out.AddLandmark(k, l);
  for (const auto& c : inner.constraints())
    if (!is_rejected(c)) (void)out.AddConstraint(c);
  for (const auto& c : inner.landmark_constraints()) (void)out.AddLandmarkConstraint(c);
  for (const auto& prior : inner.attitude_priors()) (void)out.AddAttitudePrior(prior);
  for (Key k : inner.fixed()) (void)out.SetFixed(k);
  return out;
}

}  // namespace cmap::outliers
