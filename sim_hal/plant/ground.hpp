#pragma once
// The simulated plant's ground: a flat, level, rigid floor at the world height where the CoM
// rests when landed (GroundParams::z_m, gear height included), so that arming at idle, take-off,
// landing and touchdown detection can be flown in simulation.
//
// Contact model, applied after each free RK4 step (eq. 4-5) from x⁻ to x⁺ with the wrench held:
//   contact      ⇔  p⁺_z ≤ z_m
//   F_z          = e_zᵀ (R(q⁻) f_B + Δf_W) − m g        net world vertical force of the step
//                                                       (actuators rotated to world, disturbance,
//                                                       gravity; as the plant integrates them)
//   resting      ⇔  contact ∧ F_z ≤ 0: the ground carries the vehicle and static friction holds
//                   it: p = (p⁻_x, p⁻_y, z_m), q = q⁻, v_B = 0, w_B = 0
//   otherwise    (contact, F_z > 0: lifting while still moving down): p_z = z_m and the world
//                   vertical velocity is clipped, v_W,z = max(v_W,z, 0) with v_W = R(q⁺) v_B⁺
//                   (v_B = R(q⁺)ᵀ v_W: zero up to the rounding of that round trip, ~1e-16 |v|);
//                   horizontal velocity, attitude and body rate stay as integrated
//   no contact   x = x⁺ (free flight, also the take-off: once F_z > 0 the RK4 step lifts the
//                   CoM above z_m and nothing here acts)
// A touchdown is therefore inelastic: the downward velocity is removed in the step that reaches
// z_m, and if the vehicle is then resting its horizontal velocity and body rate go too.
//
// Limits (what the model does not do): no tipping or rolling over the gear (the attitude is kept
// as it touched down, even tilted: the ground carries the CoM, not feet); no bounce; unbounded
// static friction (a resting vehicle never slides, whatever the horizontal force or torque);
// torques do not lift the vehicle, only F_z does; the horizontal motion and rotation of the
// touchdown step itself (≤ |v_xy| dt and |w| dt) are dropped; no ground effect on the rotors.
// Everything here is noexcept, allocation-free and fixed-size.
#include <algorithm>
#include <cmath>

#include "core/model/rigid_body.hpp"
#include "sim_hal/plant/plant_params.hpp"

namespace omav::sim {

/// At rest on the ground start: CoM at (start_x_m, start_y_m, z_m), attitude a yaw about +z_W.
inline RigidBodyState ground_start_state(const GroundParams& g) noexcept {
  RigidBodyState s;
  s.p_W_m = Vec3(g.start_x_m, g.start_y_m, g.z_m);
  s.q_WB = Quat(std::cos(0.5 * g.start_yaw_rad), 0.0, 0.0, std::sin(0.5 * g.start_yaw_rad));
  return s;
}

/// F_z above: world vertical component of actuator force f_B (rotated by q_WB), the world force
/// disturbance and gravity, in N.
inline double net_vertical_force_W_N(const RigidBodyParams& body, const Quat& q_WB, const Vec3& f_B_N,
                                     const Vec3& df_W_N) noexcept {
  return (q_WB * f_B_N).z() + df_W_N.z() - body.mass_kg * body.gravity_m_s2;
}

/// Applies the contact model above to `after` (x⁺, the free step from `before`, x⁻) with the
/// step's net vertical force F_z. Returns whether the vehicle is in contact (p⁺_z ≤ z_m).
inline bool apply_ground_contact(double z_m, const RigidBodyState& before, double F_z_W_N,
                                 RigidBodyState& after) noexcept {
  if (!(after.p_W_m.z() <= z_m)) return false;
  if (F_z_W_N <= 0.0) {  // resting: held by the ground and by static friction
    after.p_W_m = Vec3(before.p_W_m.x(), before.p_W_m.y(), z_m);
    after.q_WB = before.q_WB;
    after.v_B_m_s.setZero();
    after.w_B_rad_s.setZero();
    return true;
  }
  after.p_W_m.z() = z_m;  // lifting but still moving down: stop the penetration only
  Vec3 v_W = after.q_WB * after.v_B_m_s;
  v_W.z() = std::max(v_W.z(), 0.0);
  after.v_B_m_s = after.q_WB.conjugate() * v_W;
  return true;
}

}  // namespace omav::sim
