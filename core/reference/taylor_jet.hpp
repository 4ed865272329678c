#pragma once
// Truncated Taylor series in time, f(t+h) = Σ_k c_k h^k, k ≤ K. Arithmetic on jets gives
// exact time derivatives of compositions (f^(k) = k! c_k) without finite differences; the
// references use it so that v, a, jerk, ω, ω̇, ω̈ are consistent with p and q by construction.
#include <array>
#include <cmath>
#include <cstddef>

namespace omav {

template <std::size_t K>
struct Jet {
  std::array<double, K + 1> c{};

  static Jet constant(double v) noexcept {
    Jet j;
    j.c[0] = v;
    return j;
  }
  /// k-th time derivative.
  double derivative(std::size_t k) const noexcept {
    double f = 1.0;
    for (std::size_t i = 2; i <= k; ++i) f *= static_cast<double>(i);
    return f * c[k];
  }
  /// d/dt as a jet of order K-1 (stored in order K, top coefficient zero).
  Jet dt() const noexcept {
    Jet d;
    for (std::size_t k = 0; k < K; ++k) d.c[k] = static_cast<double>(k + 1) * c[k + 1];
    return d;
  }
  Jet operator+(const Jet& o) const noexcept {
    Jet r;
    for (std::size_t k = 0; k <= K; ++k) r.c[k] = c[k] + o.c[k];
    return r;
  }
  Jet operator-(const Jet& o) const noexcept {
    Jet r;
    for (std::size_t k = 0; k <= K; ++k) r.c[k] = c[k] - o.c[k];
    return r;
  }
  Jet operator-() const noexcept {
    Jet r;
    for (std::size_t k = 0; k <= K; ++k) r.c[k] = -c[k];
    return r;
  }
  Jet operator*(double s) const noexcept {
    Jet r;
    for (std::size_t k = 0; k <= K; ++k) r.c[k] = s * c[k];
    return r;
  }
  Jet operator*(const Jet& o) const noexcept {  // Cauchy product
    Jet r;
    for (std::size_t k = 0; k <= K; ++k)
      for (std::size_t i = 0; i <= k; ++i) r.c[k] += c[i] * o.c[k - i];
    return r;
  }
};

/// sin and cos of a jet by the standard recurrences k s_k = Σ j a_j c_{k−j}, k c_k = −Σ j a_j s_{k−j}.
template <std::size_t K>
void sincos(const Jet<K>& a, Jet<K>& s, Jet<K>& co) noexcept {
  s.c[0] = std::sin(a.c[0]);
  co.c[0] = std::cos(a.c[0]);
  for (std::size_t k = 1; k <= K; ++k) {
    double ss = 0.0, cc = 0.0;
    for (std::size_t j = 1; j <= k; ++j) {
      const double ja = static_cast<double>(j) * a.c[j];
      ss += ja * co.c[k - j];
      cc -= ja * s.c[k - j];
    }
    s.c[k] = ss / static_cast<double>(k);
    co.c[k] = cc / static_cast<double>(k);
  }
}

}  // namespace omav
