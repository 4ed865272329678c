#pragma once
// Finite-difference weights on arbitrarily spaced nodes (B. Fornberg, "Generation of finite
// difference formulas on arbitrarily spaced grids", Math. Comp. 51(184), 1988): w[j][k] such
// that Σ_j w[j][k] f(x_j) is the k-th derivative at z of the polynomial of degree n−1 through
// the n points (x_j, f(x_j)). Exact for polynomials of degree ≤ n−1; for a smooth f the
// error of the k-th derivative is O(h^(n−k)) (h the stencil spacing).
// The recurrence builds the weights of the first i+1 nodes from those of the first i:
// adding node x_i multiplies the Lagrange basis polynomials by (x − x_i)/(x_j − x_i) (old
// nodes j) and creates the new basis polynomial of x_i, and the derivative weights follow
// from the Leibniz rule applied to those products at z.
// noexcept, allocation-free, O(n² K).
#include <cstddef>

namespace omav {

inline constexpr std::size_t kStencilMaxNodes = 5;
inline constexpr std::size_t kStencilMaxOrder = 3;

/// w[j][k], k ≤ kStencilMaxOrder, for n ≤ kStencilMaxNodes distinct nodes x[0..n).
inline void stencil_weights(double z, const double* x, std::size_t n,
                            double w[kStencilMaxNodes][kStencilMaxOrder + 1]) noexcept {
  constexpr std::size_t K = kStencilMaxOrder;
  for (std::size_t j = 0; j < kStencilMaxNodes; ++j)
    for (std::size_t k = 0; k <= K; ++k) w[j][k] = 0.0;
  if (n == 0) return;
  w[0][0] = 1.0;
  double prod_prev = 1.0;   // Π_{j<i−1} (x_{i−1} − x_j)
  double dz_prev = x[0] - z;
  for (std::size_t i = 1; i < n; ++i) {
    const std::size_t kmax = i < K ? i : K;
    double prod = 1.0;       // Π_{j<i} (x_i − x_j)
    const double dz_last = dz_prev;  // x_{i−1} − z
    const double dz = x[i] - z;
    for (std::size_t j = 0; j < i; ++j) {
      const double dx = x[i] - x[j];
      prod *= dx;
      if (j == i - 1) {  // the new node's basis polynomial, from node i−1's
        for (std::size_t k = kmax; k >= 1; --k)
          w[i][k] = prod_prev * (static_cast<double>(k) * w[i - 1][k - 1] - dz_last * w[i - 1][k]) / prod;
        w[i][0] = -prod_prev * dz_last * w[i - 1][0] / prod;
      }
      for (std::size_t k = kmax; k >= 1; --k)  // old node j times (x − x_i)/(x_j − x_i)
        w[j][k] = (dz * w[j][k] - static_cast<double>(k) * w[j][k - 1]) / dx;
      w[j][0] = dz * w[j][0] / dx;
    }
    prod_prev = prod;
    dz_prev = dz;
  }
}

}  // namespace omav
