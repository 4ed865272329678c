#include "core/estimation/chi_square.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace omav {
namespace {

// Reference values: standard chi-square tables (e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.4).
TEST(ChiSquare, QuantilesMatchTables) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1.0), 3.841, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.95, 6.0), 12.592, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.99, 6.0), 16.812, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.999, 6.0), 22.458, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.025, 18.0), 8.231, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.975, 18.0), 31.526, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.975, 100.0), 129.561, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.025, 100.0), 74.222, 1e-3);
}

TEST(ChiSquare, EvenDofCdfMatchesClosedForm) {
  // For 2k dof: F(x) = 1 − e^{−x/2} Σ_{i<k} (x/2)^i / i!.
  for (double x : {0.3, 2.0, 6.0, 12.5, 30.0}) {
    const double h = 0.5 * x;
    const double f6 = 1.0 - std::exp(-h) * (1.0 + h + h * h / 2.0);
    EXPECT_NEAR(chi_square_cdf(x, 6.0), f6, 1e-13) << x;
    EXPECT_NEAR(chi_square_cdf(x, 2.0), 1.0 - std::exp(-h), 1e-13) << x;
  }
}

TEST(ChiSquare, QuantileInvertsCdfForLargeDof) {
  for (double dof : {540.0, 900.0, 5400.0}) {
    for (double p : {0.025, 0.5, 0.975}) {
      EXPECT_NEAR(chi_square_cdf(chi_square_quantile(p, dof), dof), p, 1e-10);
    }
  }
}

TEST(ChiSquare, InvalidArgumentsGiveNaN) {
  EXPECT_TRUE(std::isnan(chi_square_quantile(1.0, 6.0)));
  EXPECT_TRUE(std::isnan(chi_square_quantile(0.5, 0.0)));
  EXPECT_TRUE(std::isnan(chi_square_quantile(std::nan(""), 6.0)));
}

}  // namespace
}  // namespace omav
