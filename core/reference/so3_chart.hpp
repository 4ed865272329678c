#pragma once
// Rotation in a local chart of SO(3): q(t) = q₀ ⊗ Exp(φ(t)), with the quaternion exponential
//   Exp(φ) = [cos(θ/2), sin(θ/2)/θ · φ],  θ = |φ|
// (quaternion.hpp's quat_exp). The body rate of such a motion does not depend on q₀:
//   ω_B = 2 Im(q⁻¹ ⊗ q̇) = 2 Im(Exp(φ)⁻¹ ⊗ d/dt Exp(φ)) = J_r(φ) φ̇
// (J_r the right Jacobian of SO(3)), and ω̇_B, ω̈_B follow by differentiating once and twice.
// body_rates() evaluates ω, ω̇, ω̈ with Taylor jets (taylor_jet.hpp), so they are the exact
// derivatives of the chart motion. cos(θ/2) and sin(θ/2)/θ are entire functions of x = θ² and
// are summed as power series in x (no division by θ, exact at θ = 0, converged to double
// precision for θ ≤ 2π with kSeriesTerms terms).
// chart_rates() inverts body_rates() at a given φ. The map is triangular:
//   ω = J_r φ̇,   ω̇ = J_r φ̈ + (terms in φ, φ̇),   ω̈ = J_r φ⃛ + (terms in φ, φ̇, φ̈)
// so φ̇, φ̈, φ⃛ are found one after the other, each by one solve with J_r (invertible for θ < 2π).
// All functions are noexcept and allocation-free.
#include "core/math/quaternion.hpp"
#include "core/reference/taylor_jet.hpp"

namespace omav::so3 {

inline constexpr int kSeriesTerms = 24;

/// Motion in the body frame: ω_B and its first two time derivatives.
struct BodyRates {
  Vec3 w_B_rad_s{Vec3::Zero()};
  Vec3 wdot_B_rad_s2{Vec3::Zero()};
  Vec3 wddot_B_rad_s3{Vec3::Zero()};
};

/// Chart derivatives φ̇, φ̈, φ⃛ (rad/s, rad/s², rad/s³).
struct ChartRates {
  Vec3 d1{Vec3::Zero()};
  Vec3 d2{Vec3::Zero()};
  Vec3 d3{Vec3::Zero()};
};

/// Exp(φ) at the chart point φ (= quat_exp(φ), summed as a series; unit up to rounding).
Quat chart_exp(const Vec3& phi) noexcept;

/// ω, ω̇, ω̈ of q₀ ⊗ Exp(φ(t)) where φ(t) has the value phi and the derivatives r.
BodyRates body_rates(const Vec3& phi, const ChartRates& r) noexcept;

/// The chart derivatives at phi that give the body rates b (inverse of body_rates).
ChartRates chart_rates(const Vec3& phi, const BodyRates& b) noexcept;

}  // namespace omav::so3
