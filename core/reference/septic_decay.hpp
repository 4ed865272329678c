#pragma once
// A degree-7 polynomial per axis that starts at a value with given 1st..3rd derivatives and
// reaches zero with zero 1st..3rd derivatives after T (C³ at both ends). The correction of a
// blend (core/reference/reference_blend.hpp) is one such polynomial for position and one for
// the attitude's rotation vector.
//
// With s = τ/T, x(τ) = X(s) = Σ_{k=0}^{7} b_k s^k. The start fixes b0 = x0, b1 = ẋ0 T,
// b2 = ẍ0 T²/2, b3 = x⃛0 T³/6; X(1) = X'(1) = X''(1) = X'''(1) = 0 gives M [b4..b7]ᵀ = r with
//   M = [1 1 1 1; 4 5 6 7; 12 20 30 42; 24 60 120 210],
//   r = −[b0+b1+b2+b3, b1+2b2+3b3, 2b2+6b3, 6b3],
// and M⁻¹ = [35 −15 5/2 −1/6; −84 39 −7 1/2; 70 −34 13/2 −1/2; −20 10 −2 1/6] (exact).
// For x0 = 1 and zero start derivatives this is 1 − (35s⁴ − 84s⁵ + 70s⁶ − 20s⁷).
// Fixed-size, noexcept, allocation-free.
#include "core/math/quaternion.hpp"
#include "core/reference/taylor_jet.hpp"

namespace omav {

class SepticDecay3 {
 public:
  /// x0[k] is the k-th derivative at τ = 0 (k = 0..3); T > 0.
  void init(const Vec3 (&x0)[4], double T_s) noexcept {
    T_s_ = T_s;
    const double T2 = T_s * T_s;
    for (int i = 0; i < 3; ++i) {
      const double b0 = x0[0](i), b1 = x0[1](i) * T_s, b2 = x0[2](i) * T2 / 2.0,
                   b3 = x0[3](i) * T2 * T_s / 6.0;
      const double r0 = -(b0 + b1 + b2 + b3), r1 = -(b1 + 2.0 * b2 + 3.0 * b3),
                   r2 = -(2.0 * b2 + 6.0 * b3), r3 = -6.0 * b3;
      double* b = b_[i];
      b[0] = b0;
      b[1] = b1;
      b[2] = b2;
      b[3] = b3;
      b[4] = 35.0 * r0 - 15.0 * r1 + 2.5 * r2 - r3 / 6.0;
      b[5] = -84.0 * r0 + 39.0 * r1 - 7.0 * r2 + 0.5 * r3;
      b[6] = 70.0 * r0 - 34.0 * r1 + 6.5 * r2 - 0.5 * r3;
      b[7] = -20.0 * r0 + 10.0 * r1 - 2.0 * r2 + r3 / 6.0;
    }
  }
  double duration_s() const noexcept { return T_s_; }

  /// Taylor jet in time of axis i at τ (clamped to [0, T]: zero at and after T).
  Jet<3> jet(int i, double tau_s) const noexcept {
    Jet<3> x;
    if (tau_s >= T_s_) return x;
    const double s = tau_s <= 0.0 ? 0.0 : tau_s / T_s_;
    const double* b = b_[i];
    // Horner with shifted coefficients: X, X1, X2, X3 end as the Taylor coefficients of X at
    // s (X, X', X''/2, X'''/6); in time τ the k-th one scales by 1/T^k.
    double X = 0.0, X1 = 0.0, X2 = 0.0, X3 = 0.0;
    for (int k = 7; k >= 0; --k) {
      X3 = X3 * s + X2;
      X2 = X2 * s + X1;
      X1 = X1 * s + X;
      X = X * s + b[k];
    }
    const double iT = 1.0 / T_s_;
    x.c[0] = X;
    x.c[1] = X1 * iT;
    x.c[2] = X2 * iT * iT;
    x.c[3] = X3 * iT * iT * iT;
    return x;
  }

 private:
  double T_s_{1.0};
  double b_[3][8]{};
};

}  // namespace omav
