#pragma once
// Chi-square distribution: CDF and quantile, for the EKF's innovation gate and for the
// consistency tests (NEES/NIS bounds). Uses the regularised lower incomplete gamma function
// P(k/2, x/2) (series below a+1, Lentz continued fraction above). noexcept, allocation-free;
// the quantile iterates (bisection, ≤ 200 steps), so call it at configuration time.

namespace omav {

/// Regularised lower incomplete gamma P(a, x), a > 0, x ≥ 0.
double gamma_p(double a, double x) noexcept;

/// P(X ≤ x) for X ~ χ²(dof).
double chi_square_cdf(double x, double dof) noexcept;

/// x such that P(X ≤ x) = p for X ~ χ²(dof), 0 < p < 1 (relative accuracy ~1e-12).
double chi_square_quantile(double p, double dof) noexcept;

}  // namespace omav
