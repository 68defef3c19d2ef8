#include "outliers/consistency.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace cmap::outliers {

StatusOr<CycleResult> EvaluateCycle(const RelativePose& z_ik, const RelativePose& T_bk_bl,
                                    const RelativePose& z_jl, const RelativePose& T_aj_ai) {
  // Compose left to right; Compose propagates each factor's perturbation
  // through the ones after it, which is the sum of the header.
  const RelativePose cycle = Compose(Compose(Compose(z_ik, T_bk_bl), Inverse(z_jl)), T_aj_ai);
  CycleResult result;
  result.error = LogSE3(cycle.T_from_to);
  result.covariance = cycle.covariance;
  if (!result.error.allFinite() || !result.covariance.allFinite()) {
    return InvalidArgument("cycle error or covariance is not finite");
  }
  Eigen::LLT<Matrix6d> llt(result.covariance);
  if (llt.info() != Eigen::Success) return InvalidArgument("cycle covariance is not positive definite");
  result.mahalanobis2 = result.error.dot(llt.solve(result.error));
  if (!std::isfinite(result.mahalanobis2)) return InvalidArgument("cycle distance is not finite");
  return result;
}

}  // namespace cmap::outliers
