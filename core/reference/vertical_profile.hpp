#pragma once
// Vertical travel at constant attitude: the base of takeoff and land. With s(·) the phase
// ramp of core/reference/phase_ramp.hpp (ṡ from 0 to 1 over T_r, C³: a = j = 0 at both ends
// of the ramp),
//   z(t) = z0 + dir · v_c · [s(t − t0) − s(t − t0 − t_c)]
// accelerates to v_c, cruises, and decelerates to rest after travelling v_c·t_c (t_c = +∞:
// never stops). The two ramps may overlap (short travel): the speed then peaks below v_c
// and the distance is still v_c·t_c. Peak acceleration v_c·σ'max/T_r with σ'max = 15/8
// (smootherstep), so T_r = (15/8) v_c / a_max gives |z̈| ≤ a_max. noexcept, no heap.
#include <cmath>
#include <limits>

#include "core/reference/phase_ramp.hpp"
#include "core/reference/reference.hpp"

namespace omav {

class VerticalProfile final : public Reference {
 public:
  /// σ'max of smootherstep: peak ṡ̇ is kPeakRampSlope / T_r.
  static constexpr double kPeakRampSlope = 15.0 / 8.0;

  /// speed_m_s, accel_m_s2 > 0; travel_m > 0 or +∞ (never stops); dir +1 up, −1 down.
  void set(const Vec3& p0_W_m, const Quat& q_WB, double t0_s, double dir, double speed_m_s,
           double accel_m_s2, double travel_m) noexcept {
    p0_W_m_ = p0_W_m;
    q_WB_ = q_WB.normalized();
    t0_s_ = t0_s;
    dir_ = dir >= 0.0 ? 1.0 : -1.0;
    v_c_ = speed_m_s;
    ramp_s_ = kPeakRampSlope * speed_m_s / accel_m_s2;
    t_c_s_ = std::isinf(travel_m) ? std::numeric_limits<double>::infinity() : travel_m / speed_m_s;
  }
  ReferencePoint evaluate(double t_s) const noexcept override {
    const double tau = t_s - t0_s_;
    const Jet<3> s1 = phase_ramp(tau, ramp_s_);
    const Jet<3> s2 = phase_ramp(tau - t_c_s_, ramp_s_);  // all zero while tau < t_c (or t_c = ∞)
    const Jet<3> d = (s1 - s2) * (dir_ * v_c_);
    ReferencePoint r;
    r.p_W_m = p0_W_m_;
    r.p_W_m.z() += d.derivative(0);
    r.v_W_m_s.z() = d.derivative(1);
    r.a_W_m_s2.z() = d.derivative(2);
    r.j_W_m_s3.z() = d.derivative(3);
    r.q_WB = q_WB_;
    return r;
  }
  const char* name() const noexcept override { return "vertical"; }
  /// When the travel has ended and the profile is at rest (+∞ if it never stops).
  double end_s() const noexcept { return t0_s_ + t_c_s_ + ramp_s_; }
  /// When the acceleration phase has ended (constant speed or deceleration from here).
  double ramp_end_s() const noexcept { return t0_s_ + ramp_s_; }

 private:
  Vec3 p0_W_m_{Vec3::Zero()};
  Quat q_WB_{Quat::Identity()};
  double t0_s_{0.0}, dir_{1.0}, v_c_{0.0}, ramp_s_{0.0}, t_c_s_{0.0};
};

}  // namespace omav
