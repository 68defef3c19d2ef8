// From a measurement's covariance to the information matrix a PoseGraph takes.
//
// A detection's or sighting's covariance comes from a file or from another robot. A singular
// one (positive semi-definite: a zero variance, two perfectly correlated axes) has no inverse,
// and inverting it anyway, or its round-off-perturbed near-copy, yields inf/NaN or entries of
// 1e16 that let one measurement pin the whole graph. This is the one place that inverts such a
// covariance; every refusal says why.
#pragma once

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap {

// The largest ratio of a covariance's largest to smallest eigenvalue that is still inverted:
// beyond it the smallest eigenvalue is round-off of a singular matrix (double precision
// resolves about 1e-16 of the largest one), not a measured variance.
inline constexpr double kMaxCovarianceCondition = 1e12;

// The inverse of `covariance` (6x6, tangent order [translation; rotation], any units), made
// exactly symmetric. Fails with INVALID_ARGUMENT whose message names the reason:
//   "covariance has non-finite entries", "covariance is not symmetric" (|C - C^T| > 1e-9 max|C|),
//   "covariance is not positive definite (smallest eigenvalue E)" for a singular (E = 0) or
//   indefinite (E < 0) one, "covariance is singular to working precision (condition number K
//   > 1e12)", and "information has non-finite entries" when the inverse overflows.
// Pure function, thread-safe.
StatusOr<Matrix6d> InformationFromCovariance(const Matrix6d& covariance);

}  // namespace cmap
