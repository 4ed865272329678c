#pragma once
// Shared checks of the Reference contract for the reference tests (tests/core/reference): central finite
// differences of every derivative, sample equality, and the project's vehicle (config/omav.yaml).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/model/rigid_body.hpp"
#include "core/reference/reference.hpp"
#include "core/reference/wrench_demand.hpp"

namespace omav::test {

// config/omav.yaml defaults, replicated: vehicle.mass_kg 4.5, inertia_kg_m2 [0.10 0.10 0.18],
// gravity 9.81; nmpc.bounds force/torque = vehicle.wrench_limits (force_N [40 40 90],
// torque_Nm [6 6 4], symmetric), force_rate_max_B_N_s 200, torque_rate_max_B_Nm_s 40.
inline RigidBodyParams omav_model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  P.gravity_m_s2 = 9.81;
  return P;
}
inline WrenchBounds omav_bounds() {
  WrenchBounds b;
  b.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  b.f_min_B_N = -b.f_max_B_N;
  b.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  b.fdot_max_B_N_s = Vec3::Constant(200.0);
  b.taudot_max_B_Nm_s = Vec3::Constant(40.0);
  return b;
}

/// Body rate from q by finite differences: q(t+h) = q(t−h) ⊗ exp(ω 2h) to second order.
inline Vec3 rate_fd(const Quat& a, const Quat& c, double h) {
  Quat d = a.conjugate() * c;
  if (d.w() < 0.0) d.coeffs() = -d.coeffs();
  const double vn = d.vec().norm();
  const double angle = 2.0 * std::atan2(vn, d.w());
  const Vec3 phi = vn < 1e-12 ? Vec3(2.0 * d.vec()) : Vec3(angle / vn * d.vec());
  return phi / (2.0 * h);
}

/// Every derivative in the sample at t matches a central difference (h = 2e-5) of the one
/// below it. Tolerances are relative to `scale` (≈ the size of the next derivative).
/// Returns the largest |derivative| seen, so callers can assert that the check was not vacuous.
inline double expect_consistent(const Reference& ref, double t, double tol = 1e-6) {
  constexpr double h = 2e-5;
  const ReferencePoint a = ref.evaluate(t - h), b = ref.evaluate(t), c = ref.evaluate(t + h);
  const auto fd = [&](const Vec3& x0, const Vec3& x1) -> Vec3 { return (x1 - x0) / (2.0 * h); };
  const std::string at = "t = " + std::to_string(t);
  EXPECT_LT((fd(a.p_W_m, c.p_W_m) - b.v_W_m_s).norm(), tol) << at;
  EXPECT_LT((fd(a.v_W_m_s, c.v_W_m_s) - b.a_W_m_s2).norm(), tol) << at;
  EXPECT_LT((fd(a.a_W_m_s2, c.a_W_m_s2) - b.j_W_m_s3).norm(), 10.0 * tol) << at;
  EXPECT_LT((rate_fd(a.q_WB, c.q_WB, h) - b.w_B_rad_s).norm(), tol) << at;
  EXPECT_LT((fd(a.w_B_rad_s, c.w_B_rad_s) - b.wdot_B_rad_s2).norm(), tol) << at;
  EXPECT_LT((fd(a.wdot_B_rad_s2, c.wdot_B_rad_s2) - b.wddot_B_rad_s3).norm(), 10.0 * tol) << at;
  EXPECT_NEAR(b.q_WB.norm(), 1.0, 1e-12) << at;
  double m = 0.0;
  for (const Vec3* v : {&b.v_W_m_s, &b.a_W_m_s2, &b.j_W_m_s3, &b.w_B_rad_s, &b.wdot_B_rad_s2,
                        &b.wddot_B_rad_s3})
    m = std::max(m, v->norm());
  return m;
}

/// Every field of two samples equal within tol (quaternions up to sign).
inline void expect_same_point(const ReferencePoint& x, const ReferencePoint& y, double tol,
                              const char* what) {
  EXPECT_LT((x.p_W_m - y.p_W_m).norm(), tol) << what << " p";
  EXPECT_LT((x.v_W_m_s - y.v_W_m_s).norm(), tol) << what << " v";
  EXPECT_LT((x.a_W_m_s2 - y.a_W_m_s2).norm(), tol) << what << " a";
  EXPECT_LT((x.j_W_m_s3 - y.j_W_m_s3).norm(), tol) << what << " j";
  EXPECT_LT(x.q_WB.angularDistance(y.q_WB), tol) << what << " q";
  EXPECT_LT((x.w_B_rad_s - y.w_B_rad_s).norm(), tol) << what << " w";
  EXPECT_LT((x.wdot_B_rad_s2 - y.wdot_B_rad_s2).norm(), tol) << what << " wdot";
  EXPECT_LT((x.wddot_B_rad_s3 - y.wddot_B_rad_s3).norm(), tol) << what << " wddot";
}

/// Worst use of `b` by `ref` on a fine grid (dt) over [t0, t1].
inline BoundUse fine_scan(const Reference& ref, double t0, double t1, double dt,
                          const RigidBodyParams& P, const WrenchBounds& b) {
  const int n = static_cast<int>(std::ceil((t1 - t0) / dt));
  return scan_bounds(ref, t0, t1, n, P, b);
}

/// The largest (demand / bound) over a fine grid, computed without core's wrench_demand or
/// bound_use: f_B = m Rᵀ(a − g) and τ_B = J ω̇ + ω × J ω (the model's eq. 4 solved for the
/// wrench), their rates by central differences (h = 1e-5) of those. `scale` multiplies every
/// bound (the planners' margin).
inline double independent_worst_ratio(const Reference& ref, double t0, double t1, double dt,
                                      const RigidBodyParams& P, const WrenchBounds& B,
                                      double scale = 1.0) {
  const auto f_tau = [&](double t, Vec3& f, Vec3& tau) {
    const ReferencePoint r = ref.evaluate(t);
    const Mat3 R = r.q_WB.toRotationMatrix();
    f = P.mass_kg * R.transpose() * (r.a_W_m_s2 + Vec3(0.0, 0.0, P.gravity_m_s2));
    tau = P.J_B_kg_m2 * r.wdot_B_rad_s2 + r.w_B_rad_s.cross(P.J_B_kg_m2 * r.w_B_rad_s);
  };
  double worst = 0.0;
  constexpr double h = 1e-5;
  for (double t = t0 + h; t <= t1 - h; t += dt) {
    Vec3 f, tau, fa, ta, fc, tc;
    f_tau(t, f, tau);
    f_tau(t - h, fa, ta);
    f_tau(t + h, fc, tc);
    const Vec3 fdot = (fc - fa) / (2 * h), taudot = (tc - ta) / (2 * h);
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, f(i) / (scale * B.f_max_B_N(i)));
      worst = std::max(worst, f(i) / (scale * B.f_min_B_N(i)));
      worst = std::max(worst, std::fabs(tau(i)) / (scale * B.tau_max_B_Nm(i)));
      worst = std::max(worst, std::fabs(fdot(i)) / (scale * B.fdot_max_B_N_s(i)));
      worst = std::max(worst, std::fabs(taudot(i)) / (scale * B.taudot_max_B_Nm_s(i)));
    }
  }
  return worst;
}

}  // namespace omav::test
