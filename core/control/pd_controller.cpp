#include "core/control/pd_controller.hpp"

namespace omav {

ControllerStatus PdController::compute(const ControllerInput& in, WrenchTrajectory& out) noexcept {
  if (in.ref == nullptr || !in.x.p_W_m.allFinite() || !in.x.v_B_m_s.allFinite() ||
      !in.x.q_WB.coeffs().allFinite() || !in.x.w_B_rad_s.allFinite())
    return ControllerStatus::kInvalidInput;

  const ReferencePoint r = in.ref->evaluate(in.t_s);
  const Quat q = in.x.q_WB.normalized();
  const double m = model_.mass_kg;
  const Vec3 g_W(0.0, 0.0, -model_.gravity_m_s2);

  // Translation: PD in the world frame, feed-forward a_r, gravity compensation.
  const Vec3 e_p = in.x.p_W_m - r.p_W_m;
  const Vec3 e_v = q * in.x.v_B_m_s - r.v_W_m_s;
  const Vec3 a_cmd = r.a_W_m_s2 - gains_.kp_pos_1_s2.cwiseProduct(e_p) - gains_.kd_pos_1_s.cwiseProduct(e_v);
  const Vec3 f_W = m * (a_cmd - g_W) - in.d_hat.df_W_N;

  // Rotation: body-frame error q_e = q_r⁻¹ ⊗ q.
  Quat q_e = r.q_WB.conjugate() * q;
  if (q_e.w() < 0.0) q_e.coeffs() = -q_e.coeffs();
  const Vec3 e_R = 2.0 * q_e.vec();
  const Vec3 w_r_B = q_e.conjugate() * r.w_B_rad_s;
  const Vec3 wdot_r_B = q_e.conjugate() * r.wdot_B_rad_s2;
  const Vec3 e_w = in.x.w_B_rad_s - w_r_B;
  const Mat3& J = model_.J_B_kg_m2;
  const Vec3 alpha_cmd = -gains_.kp_att_1_s2.cwiseProduct(e_R) - gains_.kd_att_1_s.cwiseProduct(e_w) + wdot_r_B;
  const Vec3 tau_B = J * alpha_cmd + in.x.w_B_rad_s.cross(J * in.x.w_B_rad_s) - in.d_hat.dtau_B_Nm;

  unsaturated_ = {q.conjugate() * f_W, tau_B};
  Wrench w = unsaturated_;
  limits_.clamp(w);

  out.t0_s = in.t_s;
  out.w0 = w;
  out.wdot.setZero();
  out.segment_s = 0.0;
  out.valid = true;
  return ControllerStatus::kOk;
}

}  // namespace omav
