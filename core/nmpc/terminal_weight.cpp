#include "core/nmpc/terminal_weight.hpp"

#include "core/nmpc/care.hpp"

namespace omav::nmpc {

void hover_error_dynamics(const RigidBodyParams& rb, MatH& A, MatHU& B) {
  A.setZero();
  B.setZero();
  B.topRows<6>().setIdentity();
  A.block<3, 3>(6, 9).setIdentity();                                  // ė_p = e_v
  A.block<3, 3>(9, 0) = Mat3::Identity() / rb.mass_kg;                // ė_v ∋ e_f/m
  A.block<3, 3>(9, 12) = -2.0 * rb.gravity_m_s2 * skew(Vec3::UnitZ()); // tilt of f = m g e_z
  A.block<3, 3>(12, 15) = 0.5 * Mat3::Identity();                      // ė_q = ½ e_ω
  A.block<3, 3>(15, 3) = rb.J_B_kg_m2.inverse();                       // ė_ω = J⁻¹ e_τ
}

VecH stage_weight_diag(const NmpcParams& p) {
  VecH w;
  w << p.q_force, p.q_torque, p.q_position, p.q_velocity, p.q_attitude, p.q_rate;
  return w;
}

VecU input_weight_diag(const NmpcParams& p) {
  VecU w;
  w << p.r_force_rate, p.r_torque_rate;
  return w;
}

TerminalWeight terminal_weight(const RigidBodyParams& rb, const NmpcParams& p) {
  MatH A;
  MatHU B;
  hover_error_dynamics(rb, A, B);
  TerminalWeight t;
  const Eigen::MatrixXd Q = stage_weight_diag(p).asDiagonal();
  const Eigen::MatrixXd R = input_weight_diag(p).asDiagonal();
  const CareResult c = solve_care(A, B, Q, R);
  t.P_care = c.P;
  t.relative_residual = c.relative_residual;
  t.ok = c.ok;
  t.Q_N = t.P_care / p.dt_s;
  return t;
}

}  // namespace omav::nmpc
