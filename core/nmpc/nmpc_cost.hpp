#pragma once
// Stage residual h of paper eq. (12) and its Jacobian, for the Gauss-Newton Hessian:
//   h = [f_B − f_ref, τ_B − τ_ref, p_W − p_r, R(q)v_B − v_r,W, q_err(q, q_r), ω_B − ω_r]
// with q_err the vector part of q ⊗ q_r⁻¹ (eq. 13, sign such that its scalar part ≥ 0).
// f_ref, τ_ref are the wrench feed-forward of the reference (see wrench_feedforward), so the
// wrench terms penalise deviations from what the trajectory needs, not the wrench itself.
// noexcept, allocation-free.
#include "core/nmpc/nmpc_model.hpp"
#include "core/reference/reference.hpp"

namespace omav::nmpc {

using MatHX = Eigen::Matrix<double, kNh, kNx>;

/// Reference of one shooting node.
struct NodeReference {
  Vec3 p_W{Vec3::Zero()};
  Vec3 v_W{Vec3::Zero()};
  Vec4 q{1.0, 0.0, 0.0, 0.0};  // w x y z
  Vec3 w_B{Vec3::Zero()};
  Vec6 wrench{Vec6::Zero()};       // [f_ref; τ_ref], body frame
  Vec6 wrench_rate{Vec6::Zero()};  // u_ref
};

/// Wrench that makes the model follow the reference exactly, from eq. (4) solved for f, τ:
///   f_ref = R_rᵀ(m(a_r − g_W) − Δf_W),  τ_ref = J ω̇_r + ω_r × Jω_r − Δτ_B.
inline Vec6 wrench_feedforward(const ModelParams& P, const ReferencePoint& r) noexcept {
  const Vec3 g_W(0.0, 0.0, -P.gravity_m_s2);
  Vec6 w;
  w.head<3>() = r.q_WB.conjugate() * (P.mass_kg * (r.a_W_m_s2 - g_W) - P.df_W_N);
  w.tail<3>() = P.J_B_kg_m2 * r.wdot_B_rad_s2 + r.w_B_rad_s.cross(P.J_B_kg_m2 * r.w_B_rad_s) -
                P.dtau_B_Nm;
  return w;
}

/// h(x) and ∂h/∂x.
inline void stage_residual(const VecX& x, const NodeReference& r, VecH& h, MatHX& Jh) noexcept {
  const Vec4 q = x.segment<4>(kQ);
  const Vec3 v = x.segment<3>(kV);
  Jh.setZero();
  h.head<6>() = x.head<6>() - r.wrench;
  Jh.block<6, 6>(0, kF).setIdentity();
  h.segment<3>(6) = x.segment<3>(kP) - r.p_W;
  Jh.block<3, 3>(6, kP).setIdentity();
  h.segment<3>(9) = rot(q, v) - r.v_W;
  const double n = q.squaredNorm();
  for (int j = 0; j < 3; ++j) Jh.block<3, 1>(9, kV + j) = rot_poly(q, Vec3::Unit(j)) / n;
  Jh.block<3, 4>(9, kQ) = rot_dq(q, v);
  // q_Δ = q ⊗ q_r⁻¹: vec = −w r_r + w_r r − r × r_r, scalar = w w_r + r·r_r (linear in q).
  const double wr = r.q(0);
  const Vec3 rr = r.q.tail<3>();
  const double w = q(0);
  const Vec3 rq = q.tail<3>();
  const double scalar = w * wr + rq.dot(rr);
  const double sgn = scalar >= 0.0 ? 1.0 : -1.0;
  h.segment<3>(12) = sgn * (-w * rr + wr * rq - rq.cross(rr));
  Jh.block<3, 1>(12, kQ) = -sgn * rr;
  Jh.block<3, 3>(12, kQ + 1) = sgn * (wr * Mat3::Identity() + skew(rr));
  h.segment<3>(15) = x.segment<3>(kW) - r.w_B;
  Jh.block<3, 3>(15, kW).setIdentity();
}

}  // namespace omav::nmpc
