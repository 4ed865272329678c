#pragma once
// The body wrench and wrench rate a reference sample needs (its feed-forward, inverse of the
// rigid-body model eq. 4), and the check of them against the NMPC's box (eq. 15) and rate
// (eq. 14) bounds. With v_W = R v_B and a_W = ṗ̇ (eq. 4-5):
//   f_B = m Rᵀ (a_W − g_W),             g_W = [0, 0, −g]
//   ḟ_B = m Rᵀ j_W − ω_B × f_B          (d/dt Rᵀ = −[ω_B]× Rᵀ)
//   τ_B = J ω̇_B + ω_B × J ω_B
//   τ̇_B = J ω̈_B + ω̇_B × J ω_B + ω_B × J ω̇_B
// Disturbances are not part of it: the planning margin leaves room for them and for feedback.
// Everything here is noexcept and allocation-free.
#include <cstdint>

#include "core/model/rigid_body.hpp"
#include "core/reference/reference.hpp"

namespace omav {

struct WrenchDemand {
  Vec3 f_B_N{Vec3::Zero()};
  Vec3 tau_B_Nm{Vec3::Zero()};
  Vec3 fdot_B_N_s{Vec3::Zero()};
  Vec3 taudot_B_Nm_s{Vec3::Zero()};
};

WrenchDemand wrench_demand(const RigidBodyParams& P, const ReferencePoint& r) noexcept;

/// The NMPC's bounds (core/nmpc/nmpc_params.hpp; core/nmpc/reference_bounds.hpp converts):
/// f_min ≤ f_B ≤ f_max, |τ_B| ≤ τ_max, |ḟ_B| ≤ ḟ_max, |τ̇_B| ≤ τ̇_max, per body axis.
struct WrenchBounds {
  Vec3 f_min_B_N{Vec3::Constant(-60.0)};
  Vec3 f_max_B_N{Vec3::Constant(60.0)};
  Vec3 tau_max_B_Nm{Vec3::Constant(5.0)};
  Vec3 fdot_max_B_N_s{Vec3::Constant(200.0)};
  Vec3 taudot_max_B_Nm_s{Vec3::Constant(40.0)};

  /// Every bound times `margin` (about zero; f_min < 0 < f_max is assumed).
  WrenchBounds scaled(double margin) const noexcept {
    return {margin * f_min_B_N, margin * f_max_B_N, margin * tau_max_B_Nm,
            margin * fdot_max_B_N_s, margin * taudot_max_B_Nm_s};
  }
};

enum class BoundKind : std::uint8_t {
  kNone,
  kForce,
  kTorque,
  kForceRate,
  kTorqueRate,
  kCorrectionAngle,  // a blend's rotation-vector correction beyond kMaxCorrectionAngle_rad
};

const char* bound_kind_name(BoundKind k) noexcept;  // "force_B_N", "torque_B_Nm", ...

/// The component of a demand closest to (or furthest beyond) its bound: ratio = value / limit
/// of that component (limit signed like value: f_min for a negative force), > 1 is outside.
struct BoundUse {
  BoundKind kind{BoundKind::kNone};
  int axis{0};          // body axis 0..2
  double t_s{0.0};      // time of the sample
  double value{0.0};    // demanded value (N, Nm, N/s, Nm/s)
  double limit{0.0};    // the bound it is compared with (already scaled by any margin)
  double ratio{0.0};    // value / limit (≥ 0)
};

/// The largest ratio over the 12 components of one demand.
BoundUse bound_use(const WrenchDemand& d, const WrenchBounds& b, double t_s) noexcept;

/// Keeps the larger of two uses (by ratio).
inline const BoundUse& worse(const BoundUse& a, const BoundUse& b) noexcept {
  return b.ratio > a.ratio ? b : a;
}

/// The worst bound use of `ref` on the grid t0 + k (t1 − t0)/samples, k = 0..samples
/// (samples + 1 evaluations; samples ≥ 1).
BoundUse scan_bounds(const Reference& ref, double t0_s, double t1_s, int samples,
                     const RigidBodyParams& P, const WrenchBounds& b) noexcept;

}  // namespace omav
