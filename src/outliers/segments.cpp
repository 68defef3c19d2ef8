#include "outliers/segments.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>

#include "graph/information.h"

namespace cmap::outliers {
namespace {

// D^-1 with D = diag(I, I/2): g2o's quaternion-vector error is half the angle.
Matrix6d TangentFromG2o() {
  Matrix6d d_inv = Matrix6d::Identity();
  d_inv.bottomRightCorner<3, 3>() *= 2.0;
  return d_inv;
}

Matrix6d Symmetric(const Matrix6d& m) { return 0.5 * (m + m.transpose()); }

// The odometry constraint joining `a` and the next key `b`, as T_a_b with
// its covariance; nullopt-like NOT_FOUND when there is none.
StatusOr<RelativePose> OdometryStep(const std::map<std::pair<Key, Key>, const PoseConstraint*>& edges,
                                    Key a, Key b) {
  const bool forward = edges.count({a, b}) > 0;
  const PoseConstraint* c = forward ? edges.at({a, b}) : (edges.count({b, a}) ? edges.at({b, a}) : nullptr);
  if (!c) return NotFound("no odometry edge");
  auto covariance = TangentCovariance(c->information);
  if (!covariance.ok()) {
    return InvalidArgument(fmt::format("odometry {}->{}: {}", KeyToString(c->from), KeyToString(c->to),
                                       covariance.status().message()));
  }
  RelativePose step{c->T_from_to, *covariance};
  return forward ? step : Inverse(step);
}

}  // namespace

StatusOr<Matrix6d> TangentCovariance(const Matrix6d& information) {
  CMAP_RETURN_IF_ERROR(CheckInformation(information));
  Eigen::LLT<Matrix6d> llt(Symmetric(information));
  if (llt.info() != Eigen::Success) return InvalidArgument("information matrix is not positive definite");
  const Matrix6d covariance_g2o = llt.solve(Matrix6d::Identity());
  const Matrix6d d_inv = TangentFromG2o();
  return Symmetric(d_inv * covariance_g2o * d_inv);
}

RelativePose Inverse(const RelativePose& x) {
  const Matrix6d ad = Adjoint(x.T_from_to);
  return {x.T_from_to.Inverse(), Symmetric(ad * x.covariance * ad.transpose())};
}

RelativePose Compose(const RelativePose& a, const RelativePose& b) {
  const Matrix6d ad = Adjoint(b.T_from_to.Inverse());
  return {a.T_from_to * b.T_from_to, Symmetric(ad * a.covariance * ad.transpose() + b.covariance)};
}

StatusOr<OdometryChain> OdometryChain::Build(const PoseGraph& inner, SegmentPoses poses) {
  std::map<std::pair<Key, Key>, const PoseConstraint*> edges;
  for (const auto& c : inner.constraints()) {
    if (c.kind == ConstraintKind::kOdometry) edges.emplace(std::make_pair(c.from, c.to), &c);
  }
  OdometryChain chain;
  chain.poses_ = poses;
  chain.nodes_.reserve(inner.poses().size());
  for (const auto& [key, T_world_node] : inner.poses()) {
    Node node;
    node.key = key;
    node.T_world_node = T_world_node;
    if (!chain.nodes_.empty()) {
      const Node& prev = chain.nodes_.back();
      auto step = OdometryStep(edges, prev.key, key);
      if (step.ok()) {
        node.piece = prev.piece;
        node.T_start_node = prev.T_start_node * step->T_from_to;
        const Matrix6d ad = Adjoint(node.T_start_node);
        node.prefix = prev.prefix + ad * step->covariance * ad.transpose();
      } else if (step.status().code() != StatusCode::kNotFound) {
        return step.status();
      } else {
        node.piece = prev.piece + 1;
      }
    }
    chain.index_.emplace(key, static_cast<int>(chain.nodes_.size()));
    chain.nodes_.push_back(node);
  }
  chain.num_pieces_ = chain.nodes_.empty() ? 0 : chain.nodes_.back().piece + 1;
  return chain;
}

StatusOr<RelativePose> OdometryChain::Between(Key from, Key to) const {
  const auto fi = index_.find(from), ti = index_.find(to);
  if (fi == index_.end() || ti == index_.end()) {
    return NotFound(fmt::format("segment {}->{}: vertex {} is not in the robot's graph",
                                KeyToString(from), KeyToString(to),
                                KeyToString(fi == index_.end() ? from : to)));
  }
  if (fi->second > ti->second) {
    auto reversed = Between(to, from);
    if (!reversed.ok()) return reversed.status();
    return Inverse(*reversed);
  }
  const Node& i = nodes_[fi->second];
  const Node& j = nodes_[ti->second];
  if (i.piece != j.piece) {
    return NotFound(fmt::format("segment {}->{}: no odometry path joins them", KeyToString(from),
                                KeyToString(to)));
  }
  RelativePose segment;
  segment.T_from_to = poses_ == SegmentPoses::kEstimate
                          ? i.T_world_node.Inverse() * j.T_world_node
                          : i.T_start_node.Inverse() * j.T_start_node;
  const Matrix6d ad_j_inv = Adjoint(j.T_start_node.Inverse());
  segment.covariance = Symmetric(ad_j_inv * (j.prefix - i.prefix) * ad_j_inv.transpose());
  return segment;
}

StatusOr<RelativePose> SegmentBetween(const PoseGraph& inner, Key from, Key to, SegmentPoses poses) {
  auto chain = OdometryChain::Build(inner, poses);
  if (!chain.ok()) return chain.status();
  return chain->Between(from, to);
}

}  // namespace cmap::outliers
