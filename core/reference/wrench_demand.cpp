#include "core/reference/wrench_demand.hpp"

#include <cmath>
#include <limits>

namespace omav {

WrenchDemand wrench_demand(const RigidBodyParams& P, const ReferencePoint& r) noexcept {
  const Mat3 Rt = r.q_WB.toRotationMatrix().transpose();
  const Vec3 g_W(0.0, 0.0, -P.gravity_m_s2);
  const Vec3& w = r.w_B_rad_s;
  const Mat3& J = P.J_B_kg_m2;
  WrenchDemand d;
  d.f_B_N = P.mass_kg * Rt * (r.a_W_m_s2 - g_W);
  d.fdot_B_N_s = P.mass_kg * Rt * r.j_W_m_s3 - w.cross(d.f_B_N);
  const Vec3 Jw = J * w;
  d.tau_B_Nm = J * r.wdot_B_rad_s2 + w.cross(Jw);
  d.taudot_B_Nm_s =
      J * r.wddot_B_rad_s3 + r.wdot_B_rad_s2.cross(Jw) + w.cross(J * r.wdot_B_rad_s2);
  return d;
}

const char* bound_kind_name(BoundKind k) noexcept {
  switch (k) {
    case BoundKind::kForce: return "force_B_N";
    case BoundKind::kTorque: return "torque_B_Nm";
    case BoundKind::kForceRate: return "force_rate_B_N_s";
    case BoundKind::kTorqueRate: return "torque_rate_B_Nm_s";
    case BoundKind::kCorrectionAngle: return "correction_angle_rad";
    case BoundKind::kNone: break;
  }
  return "none";
}

namespace {
void consider(BoundUse& u, BoundKind kind, int axis, double value, double limit,
              double t_s) noexcept {
  // A non-finite value or a non-positive limit is always outside (ratio +inf).
  double ratio = std::fabs(value) / std::fabs(limit);
  if (!std::isfinite(value) || !(std::fabs(limit) > 0.0))
    ratio = std::numeric_limits<double>::infinity();
  if (u.kind == BoundKind::kNone || ratio > u.ratio) u = {kind, axis, t_s, value, limit, ratio};
}
}  // namespace

BoundUse bound_use(const WrenchDemand& d, const WrenchBounds& b, double t_s) noexcept {
  BoundUse u;
  for (int i = 0; i < 3; ++i) {
    const double f = d.f_B_N(i);
    consider(u, BoundKind::kForce, i, f, f < 0.0 ? b.f_min_B_N(i) : b.f_max_B_N(i), t_s);
    consider(u, BoundKind::kTorque, i, d.tau_B_Nm(i), b.tau_max_B_Nm(i), t_s);
    consider(u, BoundKind::kForceRate, i, d.fdot_B_N_s(i), b.fdot_max_B_N_s(i), t_s);
    consider(u, BoundKind::kTorqueRate, i, d.taudot_B_Nm_s(i), b.taudot_max_B_Nm_s(i), t_s);
  }
  return u;
}

BoundUse scan_bounds(const Reference& ref, double t0_s, double t1_s, int samples,
                     const RigidBodyParams& P, const WrenchBounds& b) noexcept {
  const int n = samples < 1 ? 1 : samples;
  BoundUse worst;
  for (int k = 0; k <= n; ++k) {
    const double t = t0_s + (t1_s - t0_s) * static_cast<double>(k) / static_cast<double>(n);
    worst = worse(worst, bound_use(wrench_demand(P, ref.evaluate(t)), b, t));
  }
  return worst;
}

}  // namespace omav
