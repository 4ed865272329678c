#include "core/reference/rotation_reference.hpp"

namespace omav {

Jet<3> rotation_angle(const RotationReferenceParams& p, double t_s) noexcept {
  Jet<3> th;
  const double T = p.rotation_time_s;
  const double x = (t_s - p.start_s) / T;
  if (x <= 0.0) return th;
  if (x >= 1.0) {
    th.c[0] = p.angle_rad;
    return th;
  }
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x, x5 = x4 * x, x6 = x5 * x, x7 = x6 * x;
  const double s0 = 35.0 * x4 - 84.0 * x5 + 70.0 * x6 - 20.0 * x7;
  const double s1 = 140.0 * x3 - 420.0 * x4 + 420.0 * x5 - 140.0 * x6;   // dσ/dx
  const double s2 = 420.0 * x2 - 1680.0 * x3 + 2100.0 * x4 - 840.0 * x5; // d²σ/dx²
  const double s3 = 840.0 * x - 5040.0 * x2 + 8400.0 * x3 - 4200.0 * x4; // d³σ/dx³
  const double A = p.angle_rad;
  th.c[0] = A * s0;
  th.c[1] = A * s1 / T;
  th.c[2] = A * s2 / (T * T) / 2.0;
  th.c[3] = A * s3 / (T * T * T) / 6.0;
  return th;
}

ReferencePoint RotationReference::evaluate(double t_s) const noexcept {
  const Jet<3> th = rotation_angle(p_, t_s);
  ReferencePoint r;
  r.p_W_m = p_.p_W_m;
  r.q_WB = (p_.q0_WB * quat_exp(th.derivative(0) * p_.axis_B)).normalized();
  r.w_B_rad_s = th.derivative(1) * p_.axis_B;      // q̇ = q ⊗ (0, ½ a θ̇)
  r.wdot_B_rad_s2 = th.derivative(2) * p_.axis_B;
  r.wddot_B_rad_s3 = th.derivative(3) * p_.axis_B;
  return r;
}

}  // namespace omav
