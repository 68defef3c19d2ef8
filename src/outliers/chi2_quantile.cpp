#include "outliers/chi2_quantile.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace cmap::outliers {
namespace {

constexpr double kEpsilon = 1e-16;
constexpr int kMaxTerms = 10000;

// P(a, x) by its power series (Numerical Recipes 6.2.5); converges fast for x < a + 1.
double LowerGammaSeries(double a, double x) {
  double term = 1.0 / a;
  double sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * kEpsilon) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) = 1 - P(a, x) by its continued fraction (modified Lentz), for x >= a + 1.
double UpperGammaFraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < kMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEpsilon) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double RegularizedLowerGamma(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0) || !std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? LowerGammaSeries(a, x) : 1.0 - UpperGammaFraction(a, x);
}

StatusOr<double> Chi2Quantile(double probability, int dof) {
  if (!(probability > 0.0 && probability < 1.0)) {
    return InvalidArgument(fmt::format("chi-square probability {} is not in (0, 1)", probability));
  }
  if (dof < 1 || dof > 1000) {
    return InvalidArgument(fmt::format("chi-square degrees of freedom {} not in [1, 1000]", dof));
  }
  const double a = 0.5 * dof;
  // Solve P(a, y) = p for y = x / 2. The bracket [lo, hi] always holds the
  // root, so a Newton step that leaves it is replaced by bisection.
  double lo = 0.0, hi = std::max(1.0, a);
  while (RegularizedLowerGamma(a, hi) < probability) hi *= 2.0;
  double y = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double f = RegularizedLowerGamma(a, y) - probability;
    if (f < 0.0) lo = y; else hi = y;
    // dP/dy is the gamma density y^(a-1) e^-y / Gamma(a).
    const double density = std::exp((a - 1.0) * std::log(y) - y - std::lgamma(a));
    double next = density > 0.0 ? y - f / density : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - y) <= 1e-14 * y) {
      y = next;
      break;
    }
    y = next;
  }
  return 2.0 * y;
}

}  // namespace cmap::outliers
