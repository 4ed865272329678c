#pragma once
// The rigid-body state that sits exactly on a reference sample (eq. 4-5 conventions):
// position and attitude from it, velocity rotated into the body frame (v_B = R_WBᵀ v_W),
// body rate as is. omav_sim and omav_fc start their flights from it.
#include "core/model/rigid_body.hpp"
#include "core/reference/reference.hpp"

namespace omav {

inline RigidBodyState state_on_reference(const ReferencePoint& r) noexcept {
  RigidBodyState x;
  x.p_W_m = r.p_W_m;
  x.q_WB = r.q_WB;
  x.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
  x.w_B_rad_s = r.w_B_rad_s;
  return x;
}

}  // namespace omav
