#pragma once
// Quaternions whose components are Taylor jets in time (core/reference/taylor_jet.hpp), the
// exponential of a rotation-vector jet, and the body rate ω_B = 2 Im(q* ⊗ q̇) with its first
// two derivatives. Used by the blend correction, so that q, ω, ω̇, ω̈ are consistent by
// construction. Fixed-size, noexcept, allocation-free.
//
// exp of ψ (|ψ| = θ): E = [cos(θ/2), sin(θ/2)/θ · ψ]. Both scalars are entire functions of
// u = ψ·ψ (no square root, no singularity at θ = 0):
//   C(u) = cos(√u/2)      = Σ_n (−1)ⁿ uⁿ / (4ⁿ (2n)!)
//   S(u) = sin(√u/2)/√u   = Σ_n (−1)ⁿ uⁿ / (2·4ⁿ (2n+1)!)
// evaluated on the jet u(t) by Horner: kExpTermsSmall terms for u ≤ 10 (θ ≤ 3.16; the first
// omitted term and its third u-derivative are below 1e-21), else kExpTerms. For θ ≤ 3π
// (u ≤ 89) the terms stay below ~20 in magnitude and the truncated tail below 1e-30, so the
// result is exact to ~1e-14; the planners keep |ψ| ≤ kMaxCorrectionAngle_rad
// (core/reference/reference_blend.hpp).
#include <cstddef>

#include "core/math/quaternion.hpp"
#include "core/reference/taylor_jet.hpp"

namespace omav {

using Jet3 = Jet<3>;

struct JetQuat {
  Jet3 w, x, y, z;
};

inline JetQuat jet_mul(const JetQuat& a, const JetQuat& b) noexcept {  // Hamilton product
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline JetQuat jet_conj(const JetQuat& q) noexcept { return {q.w, -q.x, -q.y, -q.z}; }

inline constexpr std::size_t kExpTerms = 30;
inline constexpr std::size_t kExpTermsSmall = 14;

namespace detail {
struct ExpSeries {
  double C[kExpTerms]{};
  double S[kExpTerms]{};
};
constexpr ExpSeries make_exp_series() {
  ExpSeries e{};
  double c = 1.0, s = 0.5;  // n = 0: C = 1, S = 1/2
  for (std::size_t n = 0; n < kExpTerms; ++n) {
    e.C[n] = c;
    e.S[n] = s;
    const double m = static_cast<double>(n + 1);
    c *= -1.0 / (4.0 * (2.0 * m - 1.0) * (2.0 * m));
    s *= -1.0 / (4.0 * (2.0 * m) * (2.0 * m + 1.0));
  }
  return e;
}
inline constexpr ExpSeries kExpSeries = make_exp_series();
}  // namespace detail

/// exp(ψ/2) as a jet quaternion, ψ(t) a rotation-vector jet (q ⊗ exp(ψ/2) rotates q by ψ in
/// its body frame).
inline JetQuat jet_exp(const Jet3 (&psi)[3]) noexcept {
  const Jet3 u = psi[0] * psi[0] + psi[1] * psi[1] + psi[2] * psi[2];
  const std::size_t terms = u.c[0] <= 10.0 ? kExpTermsSmall : kExpTerms;
  Jet3 C = Jet3::constant(detail::kExpSeries.C[terms - 1]);
  Jet3 S = Jet3::constant(detail::kExpSeries.S[terms - 1]);
  for (std::size_t n = terms - 1; n-- > 0;) {
    C = C * u + Jet3::constant(detail::kExpSeries.C[n]);
    S = S * u + Jet3::constant(detail::kExpSeries.S[n]);
  }
  return {C, S * psi[0], S * psi[1], S * psi[2]};
}

/// Value (order-0 coefficients) of a jet quaternion.
inline Quat jet_value(const JetQuat& q) noexcept {
  return Quat(q.w.c[0], q.x.c[0], q.y.c[0], q.z.c[0]);
}


}  // namespace omav
