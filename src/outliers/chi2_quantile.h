// Chi-square quantiles for the PCM consistency threshold.
//
// PCM (Mangelson et al., ICRA 2018) calls two measurements consistent when
// the squared Mahalanobis distance d^2 = e^T Sigma^-1 e of the cycle they
// close is below the chi-square quantile chi2_dof^-1(p). The comparison is of
// the *squared* distance against the *lower-tail* quantile; some public
// implementations compare the unsquared distance, which is far too loose.
//
// Pure functions, thread-safe.
#pragma once

#include "common/status.h"

namespace cmap::outliers {

// The regularised lower incomplete gamma function P(a, x) for a > 0, x >= 0
// (series for x < a + 1, Lentz continued fraction above), to about 1e-14.
// Returns NaN for arguments outside that domain.
double RegularizedLowerGamma(double a, double x);

// The x with P(chi2_dof <= x) = probability, i.e. 2 * P^-1(dof / 2, p).
// Fails (INVALID_ARGUMENT) unless 0 < probability < 1 and 1 <= dof <= 1000.
// Relative accuracy about 1e-12 (Newton steps safeguarded by bisection).
StatusOr<double> Chi2Quantile(double probability, int dof);

}  // namespace cmap::outliers
