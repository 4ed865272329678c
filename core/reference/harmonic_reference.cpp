#include "core/reference/harmonic_reference.hpp"

#include "core/reference/phase_ramp.hpp"

namespace omav {

namespace {
using J = Jet<3>;
constexpr double kTwoPi = 6.283185307179586476925;

J axis_value(const HarmonicAxis& a, const J& s) noexcept {
  J arg = s * (kTwoPi / a.period_s);
  J sn, cs;
  sincos(arg, sn, cs);
  return J::constant(a.offset) + sn * a.amplitude;
}

struct JetQuat {
  J w, x, y, z;
};

JetQuat mul(const JetQuat& a, const JetQuat& b) noexcept {  // Hamilton product
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

JetQuat axis_quat(const J& angle, int axis) noexcept {
  J sn, cs;
  sincos(angle * 0.5, sn, cs);
  JetQuat q{cs, J{}, J{}, J{}};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = sn;
  return q;
}
}  // namespace

ReferencePoint HarmonicReference::evaluate(double t_s) const noexcept {
  const J s = phase_ramp(t_s, p_.ramp_s);
  ReferencePoint r;
  for (int k = 0; k < 3; ++k) {
    const J pk = axis_value(p_.position_m[k], s);
    r.p_W_m(k) = pk.derivative(0);
    r.v_W_m_s(k) = pk.derivative(1);
    r.a_W_m_s2(k) = pk.derivative(2);
    r.j_W_m_s3(k) = pk.derivative(3);
  }
  const J yaw = axis_value(p_.euler_rad[0], s);
  const J pitch = axis_value(p_.euler_rad[1], s);
  const J roll = axis_value(p_.euler_rad[2], s);
  const JetQuat q = mul(mul(axis_quat(yaw, 2), axis_quat(pitch, 1)), axis_quat(roll, 0));
  r.q_WB = Quat(q.w.c[0], q.x.c[0], q.y.c[0], q.z.c[0]);

  // ω_B = 2 Im(q* ⊗ q̇): a jet of order 2 whose coefficients give ω, ω̇, ω̈.
  const JetQuat qc{q.w, -q.x, -q.y, -q.z};
  const JetQuat qd{q.w.dt(), q.x.dt(), q.y.dt(), q.z.dt()};
  const JetQuat om = mul(qc, qd);
  const J* wv[3] = {&om.x, &om.y, &om.z};
  for (int k = 0; k < 3; ++k) {
    r.w_B_rad_s(k) = 2.0 * wv[k]->derivative(0);
    r.wdot_B_rad_s2(k) = 2.0 * wv[k]->derivative(1);
    r.wddot_B_rad_s3(k) = 2.0 * wv[k]->derivative(2);
  }
  return r;
}

}  // namespace omav
