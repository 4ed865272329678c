#pragma once
// The NMPC's prediction model: paper eq. (9)-(10) state and input on the rigid body of
// eq. (4)-(5), with the wrench as a state and its rate as the input:
//   x = [f_B(0..2) τ_B(3..5) p_W(6..8) v_B(9..11) q(12..15, w x y z) ω_B(16..18)]   (9)
//   u = [ḟ_B τ̇_B]                                                                 (10)
//   ḟ = u_f, τ̇ = u_τ,  ṗ = R(q)v,  m v̇ = f − m ω×v + m Rᵀg + RᵀΔf_W,
//   q̇ = ½ q ⊗ [0, ω],  J ω̇ = τ + Δτ_B − ω×Jω.
// R(q) is the rotation of q/|q| (as core/model/rigid_body.hpp), so sub-step drift of |q|
// never scales the rotation. The Jacobian is applied to a direction matrix analytically,
// using its block sparsity. Everything is fixed-size, noexcept and allocation-free.
#include <Eigen/Core>

#include "core/math/quaternion.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::nmpc {

inline constexpr int kNx = 19;
inline constexpr int kNu = 6;
inline constexpr int kNh = 18;  // stage residual h of eq. (12) without the input

// Offsets into x.
inline constexpr int kF = 0, kTau = 3, kP = 6, kV = 9, kQ = 12, kW = 16;

using VecX = Eigen::Matrix<double, kNx, 1>;
using VecU = Eigen::Matrix<double, kNu, 1>;
using VecH = Eigen::Matrix<double, kNh, 1>;
using MatXX = Eigen::Matrix<double, kNx, kNx>;
using MatXU = Eigen::Matrix<double, kNx, kNu>;
// Sensitivity of x with respect to [x_start; u] (the columns), as RK4 propagates it.
using MatSens = Eigen::Matrix<double, kNx, kNx + kNu>;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat43 = Eigen::Matrix<double, 4, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

/// Parameters held constant over a prediction (eq. 11): model and disturbance.
struct ModelParams {
  double mass_kg{1.0};
  Mat3 J_B_kg_m2{Mat3::Identity()};
  Mat3 J_inv{Mat3::Identity()};
  double gravity_m_s2{kGravity_m_s2};
  Vec3 df_W_N{Vec3::Zero()};
  Vec3 dtau_B_Nm{Vec3::Zero()};

  static ModelParams from(const RigidBodyParams& rb) noexcept {
    ModelParams m;
    m.mass_kg = rb.mass_kg;
    m.J_B_kg_m2 = rb.J_B_kg_m2;
    m.J_inv = rb.J_B_kg_m2.inverse();
    m.gravity_m_s2 = rb.gravity_m_s2;
    return m;
  }
};

/// R_poly(q)·v with R_poly(q) = |q|² R(q/|q|): (w² − r·r)v + 2(r·v)r + 2w r×v.
inline Vec3 rot_poly(const Vec4& q, const Vec3& v) noexcept {
  const double w = q(0);
  const Vec3 r = q.tail<3>();
  return (w * w - r.dot(r)) * v + 2.0 * r.dot(v) * r + 2.0 * w * r.cross(v);
}
/// ∂(R_poly(q)·v)/∂q (3×4).
inline Mat34 rot_poly_dq(const Vec4& q, const Vec3& v) noexcept {
  const double w = q(0);
  const Vec3 r = q.tail<3>();
  Mat34 D;
  D.col(0) = 2.0 * w * v + 2.0 * r.cross(v);
  D.rightCols<3>() = -2.0 * v * r.transpose() + 2.0 * r.dot(v) * Mat3::Identity() +
                     2.0 * r * v.transpose() - 2.0 * w * skew(v);
  return D;
}
/// R(q/|q|)·v and its derivative with respect to the 4 unnormalised coefficients.
inline Vec3 rot(const Vec4& q, const Vec3& v) noexcept { return rot_poly(q, v) / q.squaredNorm(); }
inline Mat34 rot_dq(const Vec4& q, const Vec3& v) noexcept {
  const double n = q.squaredNorm();
  return rot_poly_dq(q, v) / n - (2.0 / (n * n)) * rot_poly(q, v) * q.transpose();
}
/// Conjugate (w, −r): R(q)ᵀ·a = R(q̄)·a; its derivative with respect to q.
inline Vec4 conj(const Vec4& q) noexcept { return Vec4(q(0), -q(1), -q(2), -q(3)); }
inline Vec3 rot_T(const Vec4& q, const Vec3& a) noexcept { return rot(conj(q), a); }
inline Mat34 rot_T_dq(const Vec4& q, const Vec3& a) noexcept {
  Mat34 D = rot_dq(conj(q), a);
  D.rightCols<3>() = -D.rightCols<3>().eval();
  return D;
}

/// Ω(ω) with q ⊗ [0, ω] = Ω(ω) q and Ξ(q) with q ⊗ [0, ω] = Ξ(q) ω.
inline Mat4 omega_mat(const Vec3& w) noexcept {
  Mat4 O;
  O << 0.0, -w.x(), -w.y(), -w.z(),
       w.x(), 0.0, w.z(), -w.y(),
       w.y(), -w.z(), 0.0, w.x(),
       w.z(), w.y(), -w.x(), 0.0;
  return O;
}
inline Mat43 xi_mat(const Vec4& q) noexcept {
  Mat43 X;
  X << -q(1), -q(2), -q(3),
        q(0), -q(3), q(2),
        q(3), q(0), -q(1),
       -q(2), q(1), q(0);
  return X;
}

/// ẋ = f(x, u) (eq. 4-5 with ḟ = u_f, τ̇ = u_τ).
inline VecX model_derivative(const ModelParams& P, const VecX& x, const VecU& u) noexcept {
  const Vec4 q = x.segment<4>(kQ);
  const Vec3 v = x.segment<3>(kV);
  const Vec3 w = x.segment<3>(kW);
  const Vec3 a_W = P.df_W_N / P.mass_kg + Vec3(0.0, 0.0, -P.gravity_m_s2);
  VecX xd;
  xd.segment<6>(kF) = u;
  xd.segment<3>(kP) = rot(q, v);
  xd.segment<3>(kV) = x.segment<3>(kF) / P.mass_kg + rot_T(q, a_W) - w.cross(v);
  xd.segment<4>(kQ) = 0.5 * omega_mat(w) * q;
  xd.segment<3>(kW) =
      P.J_inv * (x.segment<3>(kTau) + P.dtau_B_Nm - w.cross(P.J_B_kg_m2 * w));
  return xd;
}

/// ẋ and its directional derivative: out = F_x·S + F_u·[0 I] for a sensitivity S of x
/// with respect to [x_start; u] (u is constant over the interval).
inline void model_derivative_sens(const ModelParams& P, const VecX& x, const VecU& u,
                                  const MatSens& S, VecX& xd, MatSens& Sd) noexcept {
  xd = model_derivative(P, x, u);
  const Vec4 q = x.segment<4>(kQ);
  const Vec3 v = x.segment<3>(kV);
  const Vec3 w = x.segment<3>(kW);
  const Vec3 a_W = P.df_W_N / P.mass_kg + Vec3(0.0, 0.0, -P.gravity_m_s2);
  const double n = q.squaredNorm();
  Mat3 R = Mat3::Zero();  // R(q/|q|) as a matrix, for ∂(Rv)/∂v
  for (int j = 0; j < 3; ++j) R.col(j) = rot_poly(q, Vec3::Unit(j)) / n;

  Sd.setZero();
  Sd.block<6, kNu>(kF, kNx).setIdentity();  // ḟ = u_f, τ̇ = u_τ
  Sd.middleRows<3>(kP).noalias() = R * S.middleRows<3>(kV);
  Sd.middleRows<3>(kP).noalias() += rot_dq(q, v) * S.middleRows<4>(kQ);
  Sd.middleRows<3>(kV) = S.middleRows<3>(kF) / P.mass_kg;
  Sd.middleRows<3>(kV).noalias() += rot_T_dq(q, a_W) * S.middleRows<4>(kQ);
  Sd.middleRows<3>(kV).noalias() += skew(v) * S.middleRows<3>(kW) - skew(w) * S.middleRows<3>(kV);
  Sd.middleRows<4>(kQ).noalias() = 0.5 * omega_mat(w) * S.middleRows<4>(kQ);
  Sd.middleRows<4>(kQ).noalias() += 0.5 * xi_mat(q) * S.middleRows<3>(kW);
  const Vec3 Jw = P.J_B_kg_m2 * w;
  const Mat3 dgyro = skew(w) * P.J_B_kg_m2 - skew(Jw);  // ∂(ω×Jω)/∂ω
  Sd.middleRows<3>(kW).noalias() = P.J_inv * S.middleRows<3>(kTau);
  Sd.middleRows<3>(kW).noalias() -= (P.J_inv * dgyro) * S.middleRows<3>(kW);
}

/// Pack a rigid-body state and a wrench into x.
inline VecX pack_state(const Wrench& w, const RigidBodyState& s) noexcept {
  VecX x;
  x.segment<3>(kF) = w.f_B_N;
  x.segment<3>(kTau) = w.tau_B_Nm;
  x.segment<3>(kP) = s.p_W_m;
  x.segment<3>(kV) = s.v_B_m_s;
  x.segment<4>(kQ) = to_wxyz(s.q_WB);
  x.segment<3>(kW) = s.w_B_rad_s;
  return x;
}

}  // namespace omav::nmpc
