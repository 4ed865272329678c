#pragma once
// Rigid-body model of the OMAV, paper eq. (4)-(5).
//   m v̇_B = f_B − m [w_B]× v_B + m R(q)ᵀ g_W + R(q)ᵀ Δf_W        (4, force row)
//   J ẇ_B = τ_B − [w_B]× J w_B + Δτ_B                             (4, torque row)
//   ṗ_W   = R(q) v_B,     q̇ = ½ q ⊗ [0, w_B]                      (5)
// The force disturbance Δf is expressed in the world frame and the torque disturbance Δτ
// in the body frame, as the paper's disturbance observer models them (eq. 17).
// Everything here is fixed-size, noexcept and allocation-free.
#include <Eigen/Core>

#include "core/math/quaternion.hpp"

namespace omav {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec13 = Eigen::Matrix<double, 13, 1>;

inline constexpr double kGravity_m_s2 = 9.81;  // paper Table I

struct RigidBodyParams {
  double mass_kg{1.0};
  Mat3 J_B_kg_m2{Mat3::Identity()};  // inertia about the centre of mass, body frame
  double gravity_m_s2{kGravity_m_s2};
};

/// Body wrench: force and torque about the centre of mass, both in the body frame.
struct Wrench {
  Vec3 f_B_N{Vec3::Zero()};
  Vec3 tau_B_Nm{Vec3::Zero()};
  Vec6 stacked() const noexcept {
    Vec6 w;
    w << f_B_N, tau_B_Nm;
    return w;
  }
  static Wrench from_stacked(const Vec6& w) noexcept { return {w.head<3>(), w.tail<3>()}; }
};

/// External disturbance as the EKF models it: force in the world frame, torque in the body.
struct Disturbance {
  Vec3 df_W_N{Vec3::Zero()};
  Vec3 dtau_B_Nm{Vec3::Zero()};
};

struct RigidBodyState {
  Vec3 p_W_m{Vec3::Zero()};
  Vec3 v_B_m_s{Vec3::Zero()};
  Quat q_WB{Quat::Identity()};  // body → world
  Vec3 w_B_rad_s{Vec3::Zero()};

  /// World-frame velocity R(q) v_B.
  Vec3 v_W_m_s() const noexcept { return q_WB * v_B_m_s; }

  /// Packed [p_W(3) v_B(3) q(4, w x y z) w_B(3)].
  Vec13 packed() const noexcept {
    Vec13 x;
    x << p_W_m, v_B_m_s, to_wxyz(q_WB), w_B_rad_s;
    return x;
  }
  static RigidBodyState unpack(const Vec13& x) noexcept {
    RigidBodyState s;
    s.p_W_m = x.segment<3>(0);
    s.v_B_m_s = x.segment<3>(3);
    s.q_WB = from_wxyz(x.segment<4>(6));
    s.w_B_rad_s = x.segment<3>(10);
    return s;
  }
};

/// ẋ of the packed state (eq. 4-5) for a body wrench and a disturbance.
/// The quaternion is not assumed unit here: the rotation uses q/|q|, so callers integrating
/// with sub-steps may renormalise whenever they like.
inline Vec13 rigid_body_derivative(const RigidBodyParams& P, const Vec13& x, const Wrench& w,
                                   const Disturbance& d) noexcept {
  const Vec3 v_B = x.segment<3>(3);
  const Quat q = from_wxyz(x.segment<4>(6)).normalized();
  const Vec3 w_B = x.segment<3>(10);
  const Mat3 R = q.toRotationMatrix();
  const Vec3 g_W(0.0, 0.0, -P.gravity_m_s2);

  Vec13 xdot;
  xdot.segment<3>(0) = R * v_B;                                                // (5)
  xdot.segment<3>(3) = (w.f_B_N + R.transpose() * d.df_W_N) / P.mass_kg       // (4)
                       - w_B.cross(v_B) + R.transpose() * g_W;
  xdot.segment<4>(6) = quat_derivative(x.segment<4>(6), w_B);                  // (5)
  const Vec3 Jw = P.J_B_kg_m2 * w_B;
  xdot.segment<3>(10) =
      P.J_B_kg_m2.inverse() * (w.tau_B_Nm + d.dtau_B_Nm - w_B.cross(Jw));     // (4)
  return xdot;
}

/// One classical RK4 step of length dt with the wrench and disturbance held; renormalises q.
inline RigidBodyState rigid_body_rk4(const RigidBodyParams& P, const RigidBodyState& s,
                                     const Wrench& w, const Disturbance& d, double dt) noexcept {
  const Vec13 x = s.packed();
  const Vec13 k1 = rigid_body_derivative(P, x, w, d);
  const Vec13 k2 = rigid_body_derivative(P, x + 0.5 * dt * k1, w, d);
  const Vec13 k3 = rigid_body_derivative(P, x + 0.5 * dt * k2, w, d);
  const Vec13 k4 = rigid_body_derivative(P, x + dt * k3, w, d);
  RigidBodyState out = RigidBodyState::unpack(x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  out.q_WB.normalize();
  return out;
}

/// Wrench that holds the body still (hover) at attitude q: f_B = −m R(q)ᵀ g_W.
inline Wrench hover_wrench(const RigidBodyParams& P, const Quat& q_WB) noexcept {
  return {q_WB.conjugate() * Vec3(0.0, 0.0, P.mass_kg * P.gravity_m_s2), Vec3::Zero()};
}

}  // namespace omav
