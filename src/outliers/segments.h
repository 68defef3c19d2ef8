// Relative poses with covariances: a measurement's uncertainty in the
// tangent space, and a robot's trajectory segment between two of its own
// vertices, composed from its odometry chain.
//
// Convention (docs/TERMINOLOGY.md, src/graph/se3_error.h): a PoseConstraint's
// `information` weighs g2o's error [translation; vector part of the unit
// quaternion], whose rotation part is half the rotation angle. Here every
// uncertainty is instead a covariance of a right perturbation in the
// tangent of SE(3): T = T_hat * ExpSE3(delta), delta = [rho; phi] (metres,
// radians). To first order g2o's error is D * delta with D = diag(I, I/2),
// so the covariance is D^-1 * information^-1 * D^-1.
//
// Thread-safety: values and const methods only; a built OdometryChain may
// be shared between threads.
#pragma once

#include <map>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/pose_graph.h"

namespace cmap::outliers {

// A relative pose T_from_to with the covariance (6x6, [rho; phi]) of its
// right perturbation.
struct RelativePose {
  Pose3 T_from_to;
  Matrix6d covariance = Matrix6d::Zero();
};

// The tangent covariance of a measurement with g2o `information`. Fails
// (INVALID_ARGUMENT, naming the defect) when the information is not finite,
// symmetric and positive definite (graph/information.h).
StatusOr<Matrix6d> TangentCovariance(const Matrix6d& information);

// The inverse measurement T_to_from with its covariance Ad(T) Sigma Ad(T)^T.
RelativePose Inverse(const RelativePose& x);

// a * b with first-order covariance Ad(b^-1) Sa Ad(b^-1)^T + Sb, treating
// the two as independent.
RelativePose Compose(const RelativePose& a, const RelativePose& b);

// Where a segment's relative pose comes from. Its covariance is always the
// odometry chain's.
enum class SegmentPoses {
  kOdometry,  // composed odometry measurements (a pure function of the edges)
  kEstimate,  // T_world_from^-1 * T_world_to from the graph's current poses
};

// One robot's odometry chain: its pose vertices in key order, each joined to
// the next by an odometry constraint (either direction). A missing odometry
// edge splits the chain into pieces; a segment exists only within one piece.
//
// Built once in O(N); each segment is then O(1): with prefix poses
// T_0_k and prefix sums S_k = sum_{m<k} Ad(T_0_{m+1}) Sigma_m Ad(T_0_{m+1})^T,
// the segment i -> j (i < j) has covariance Ad(T_0_j)^-1 (S_j - S_i) Ad(T_0_j)^-T.
class OdometryChain {
 public:
  // Fails when an odometry constraint between consecutive vertices has an
  // information matrix that is not positive definite. Other constraints
  // (loop closures, absolute, landmarks) are ignored.
  static StatusOr<OdometryChain> Build(const PoseGraph& inner,
                                       SegmentPoses poses = SegmentPoses::kOdometry);

  // T_from_to and its covariance. NOT_FOUND when either vertex is not in the
  // graph or no odometry path joins them. from == to gives the identity with
  // zero covariance.
  StatusOr<RelativePose> Between(Key from, Key to) const;

  bool Has(Key key) const { return index_.count(key) > 0; }
  int num_pieces() const { return num_pieces_; }

 private:
  struct Node {
    Key key = 0;
    int piece = 0;
    Pose3 T_start_node;     // composed odometry from the piece's first vertex
    Pose3 T_world_node;     // the graph's estimate
    Matrix6d prefix = Matrix6d::Zero();  // S_k within the piece
  };
  std::vector<Node> nodes_;
  std::map<Key, int> index_;
  SegmentPoses poses_ = SegmentPoses::kOdometry;
  int num_pieces_ = 0;
};

// OdometryChain::Build(inner, poses).Between(from, to): the function the
// peers will call on the data they exchange.
StatusOr<RelativePose> SegmentBetween(const PoseGraph& inner, Key from, Key to,
                                      SegmentPoses poses = SegmentPoses::kOdometry);

}  // namespace cmap::outliers
