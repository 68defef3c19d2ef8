// The pairwise consistency test of PCM (Mangelson et al., ICRA 2018, eq. 6)
// for two measurements between the same two trajectories.
//
// Measurement z_ik maps robot b's vertex k into robot a's vertex i (T_ai_bk),
// z_jl likewise for j and l. With the robots' own segments T_bk_bl (robot b,
// k -> l) and T_aj_ai (robot a, j -> i), the cycle
//
//   C = z_ik * T_bk_bl * z_jl^-1 * T_aj_ai          (a pose of frame a_i in itself)
//
// is the identity when both measurements are right. Its error is
// e = LogSE3(C) = [rho; phi] (metres, radians, segments.h's convention) and
// its covariance, to first order with the four factors independent and each
// X = X_hat * ExpSE3(delta), is
//
//   Sigma = sum_m Ad((X_{m+1} ... X_4)^-1) Sigma_m Ad(...)^T.
//
// The pair is consistent when d^2 = e^T Sigma^-1 e < threshold, where
// threshold = Chi2Quantile(p, 6). For loop closures of one robot, a == b and
// both segments come from that robot's odometry.
//
// Pure functions, thread-safe.
#pragma once

#include "common/status.h"
#include "outliers/segments.h"

namespace cmap::outliers {

struct CycleResult {
  Vector6d error = Vector6d::Zero();  // LogSE3(C), [rho; phi]
  Matrix6d covariance = Matrix6d::Zero();
  double mahalanobis2 = 0.0;          // e^T Sigma^-1 e
};

// The cycle z_ik * T_bk_bl * z_jl^-1 * T_aj_ai and its squared Mahalanobis
// distance. Fails (INVALID_ARGUMENT) when the composed covariance is not
// positive definite (only possible when every input covariance is singular)
// or a number is not finite.
StatusOr<CycleResult> EvaluateCycle(const RelativePose& z_ik, const RelativePose& T_bk_bl,
                                    const RelativePose& z_jl, const RelativePose& T_aj_ai);

}  // namespace cmap::outliers
