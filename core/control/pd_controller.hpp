#pragma once
// The paper's comparison controller: a 6-DoF PD on position and attitude error with gravity
// compensation and reference feed-forward, producing a body wrench saturated to the platform
// limits (a zero-order-hold WrenchTrajectory).
//   f_W = m (a_r − K_p,p e_p − K_d,p e_v) − m g_W − Δf̂_W,           f_B = R(q)ᵀ f_W
//   τ_B = J (−K_p,R e_R − K_d,R e_ω + R_eᵀ ω̇_r) + ω × J ω − Δτ̂_B
// with the body-frame attitude error q_e = q_r⁻¹ ⊗ q, e_R = 2 sgn(q_e,w) vec(q_e) and
// e_ω = ω − R_eᵀ ω_r. Gains are in 1/s² and 1/s, scaled by m and J so they read as
// closed-loop dynamics. compute() is noexcept and allocation-free.
#include "core/control/wrench_controller.hpp"
#include "core/control/wrench_limits.hpp"

namespace omav {

struct PdGains {
  Vec3 kp_pos_1_s2{Vec3::Constant(16.0)};
  Vec3 kd_pos_1_s{Vec3::Constant(7.2)};
  Vec3 kp_att_1_s2{Vec3::Constant(100.0)};
  Vec3 kd_att_1_s{Vec3::Constant(18.0)};
};

class PdController final : public WrenchController {
 public:
  PdController(const RigidBodyParams& model, const PdGains& gains, const WrenchLimits& limits) noexcept
      : model_(model), gains_(gains), limits_(limits) {}

  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override;
  const char* name() const noexcept override { return "pd"; }
  /// The wrench before saturation in the last compute() (for logging / tests).
  const Wrench& unsaturated() const noexcept { return unsaturated_; }

 private:
  RigidBodyParams model_;
  PdGains gains_;
  WrenchLimits limits_;
  Wrench unsaturated_;
};

}  // namespace omav
