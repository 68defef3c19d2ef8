#include "outliers/chi2_quantile.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::outliers {
namespace {

// Closed form for even dof = 2m: P(m, y) = 1 - e^-y sum_{n<m} y^n / n!.
double ChiSquareCdfEven(double x, int dof) {
  const double y = 0.5 * x;
  double term = 1.0, sum = 0.0;
  for (int n = 0; n < dof / 2; ++n) {
    sum += term;
    term *= y / (n + 1);
  }
  return 1.0 - std::exp(-y) * sum;
}

TEST(Chi2Quantile, MatchesPublishedSixDofValues) {
  // Published tables (three decimals): the thresholds PCM uses.
  EXPECT_NEAR(*Chi2Quantile(0.90, 6), 10.645, 5e-4);
  EXPECT_NEAR(*Chi2Quantile(0.95, 6), 12.592, 5e-4);
  EXPECT_NEAR(*Chi2Quantile(0.99, 6), 16.812, 5e-4);
  // More digits, from the same tables: 3.841459 (1 dof, 0.95), 5.991465 (2 dof, 0.95).
  EXPECT_NEAR(*Chi2Quantile(0.95, 1), 3.841459, 1e-6);
  EXPECT_NEAR(*Chi2Quantile(0.95, 2), 5.991465, 1e-6);
}

TEST(Chi2Quantile, InvertsTheClosedFormCdf) {
  for (int dof : {2, 4, 6, 12}) {
    for (double p : {1e-6, 0.01, 0.3, 0.5, 0.9, 0.999, 1 - 1e-9}) {
      const auto x = Chi2Quantile(p, dof);
      ASSERT_TRUE(x.ok());
      EXPECT_NEAR(ChiSquareCdfEven(*x, dof), p, 1e-11)
          << "dof " << dof << " p " << p << " x " << *x;
    }
  }
}

TEST(Chi2Quantile, TwoDofHasTheLogForm) {
  for (double p : {0.1, 0.5, 0.95, 0.9999}) EXPECT_NEAR(*Chi2Quantile(p, 2), -2.0 * std::log(1 - p), 1e-10);
}

TEST(Chi2Quantile, OddDofRoundTripsThroughTheGammaFunction) {
  for (int dof : {1, 3, 5, 7, 99}) {
    for (double p : {0.05, 0.5, 0.95}) {
      EXPECT_NEAR(RegularizedLowerGamma(0.5 * dof, 0.5 * *Chi2Quantile(p, dof)), p, 1e-12);
    }
  }
  // P(1/2, x/2) = erf(sqrt(x/2)) for one degree of freedom.
  for (double x : {0.1, 1.0, 3.0, 10.0}) EXPECT_NEAR(RegularizedLowerGamma(0.5, 0.5 * x), std::erf(std::sqrt(0.5 * x)), 1e-13);
}

TEST(Chi2Quantile, RefusesBadArguments) {
  EXPECT_FALSE(Chi2Quantile(0.0, 6).ok());
  EXPECT_FALSE(Chi2Quantile(1.0, 6).ok());
  EXPECT_FALSE(Chi2Quantile(std::nan(""), 6).ok());
  EXPECT_FALSE(Chi2Quantile(0.5, 0).ok());
  EXPECT_TRUE(std::isnan(RegularizedLowerGamma(-1.0, 1.0)));
}

}  // namespace
}  // namespace cmap::outliers
