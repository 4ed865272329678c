#pragma once
// Path phase s(t): starts at rest and reaches unit speed after ramp_s, smoothly, so that a
// reference starting from hover has continuous velocity, acceleration and jerk:
//   ṡ = σ(t/T) with σ(x) = 6x⁵ − 15x⁴ + 10x³ (C² "smootherstep"), s = T(x⁶ − 3x⁵ + 2.5x⁴),
//   and after the ramp s = T/2 + (t − T).
#include "core/reference/taylor_jet.hpp"

namespace omav {

/// The phase as a jet of order 3 at time t (t < 0 holds at s = 0).
inline Jet<3> phase_ramp(double t_s, double ramp_s) noexcept {
  Jet<3> s;
  if (t_s <= 0.0) return s;
  if (ramp_s <= 0.0 || t_s >= ramp_s) {
    s.c[0] = (ramp_s > 0.0 ? 0.5 * ramp_s : 0.0) + (t_s - (ramp_s > 0.0 ? ramp_s : 0.0));
    s.c[1] = 1.0;
    return s;
  }
  const double T = ramp_s, x = t_s / T;
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x, x5 = x4 * x, x6 = x5 * x;
  s.c[0] = T * (x6 - 3.0 * x5 + 2.5 * x4);
  s.c[1] = 6.0 * x5 - 15.0 * x4 + 10.0 * x3;                        // ṡ
  s.c[2] = (30.0 * x4 - 60.0 * x3 + 30.0 * x2) / T / 2.0;           // s̈ / 2!
  s.c[3] = (120.0 * x3 - 180.0 * x2 + 60.0 * x) / (T * T) / 6.0;    // s⃛ / 3!
  return s;
}

}  // namespace omav
