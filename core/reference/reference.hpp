#pragma once
// A 6-DoF reference trajectory, evaluated analytically at any time.
// Every sample is self-consistent: v = ṗ, a = p̈, w_B from q̇ (w_B = 2 q⁻¹ ⊗ q̇),
// wdot_B = ẇ_B, and one derivative more of each (jerk, ẅ_B). evaluate() is noexcept and allocation-free (called at 100 Hz).
#include "core/math/quaternion.hpp"

namespace omav {

struct ReferencePoint {
  Vec3 p_W_m{Vec3::Zero()};
  Vec3 v_W_m_s{Vec3::Zero()};
  Vec3 a_W_m_s2{Vec3::Zero()};
  Vec3 j_W_m_s3{Vec3::Zero()};        // jerk, for wrench-rate feed-forward
  Quat q_WB{Quat::Identity()};
  Vec3 w_B_rad_s{Vec3::Zero()};       // reference body rate (paper: r ω_r)
  Vec3 wdot_B_rad_s2{Vec3::Zero()};   // its derivative, for torque feed-forward
  Vec3 wddot_B_rad_s3{Vec3::Zero()};  // second derivative, for torque-rate feed-forward
};

class Reference {
 public:
  virtual ~Reference() = default;
  virtual ReferencePoint evaluate(double t_s) const noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

}  // namespace omav
