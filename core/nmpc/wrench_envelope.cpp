#include "core/nmpc/wrench_envelope.hpp"

#include <cmath>
#include <limits>

#include "core/allocation/allocator.hpp"

namespace omav::nmpc {

WrenchEnvelope make_wrench_envelope(const PlatformGeometry& g, const EnvelopeOptions& opt) {
  const Allocator alloc(g);  // A⁺ of eq. 7 (throws on rank < 6)
  const AllocPinv& Ap = alloc.A_pinv();
  WrenchEnvelope e;
  e.n_units = g.n_units;
  e.options = opt;
  e.tilt_rate_max_rad_s = g.tilt_rate_limit_rad_s;
  int c = 0;
  for (int i = 0; i < g.n_units && i < kMaxEnvelopeUnits; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const TiltUnit& u = g.units[s];
    const double kf_n = static_cast<double>(u.rotors) * g.rotor.thrust_coeff_N_s2;
    e.thrust_idle_N[s] = kf_n * g.rotor.speed_min_rad_s * g.rotor.speed_min_rad_s;
    e.thrust_max_N[s] = kf_n * g.rotor.speed_max_rad_s * g.rotor.speed_max_rad_s;
    e.tilt_locked[s] = u.tilt_locked;
    e.M[s].setZero();
    if (u.tilt_locked) {
      e.M[s].row(1) = Ap.row(c);
      c += 1;
    } else {
      e.M[s] = Ap.middleRows(c, 2);
      c += 2;
    }
  }
  return e;
}

void envelope_rows(const WrenchEnvelope& env, const Eigen::Matrix<double, 6, 1>& w_bar,
                   const Eigen::Matrix<double, 6, 1>& u_bar, bool has_x, bool has_u,
                   Eigen::Matrix<double, kEnvelopeRows, 6>& dx,
                   Eigen::Matrix<double, kEnvelopeRows, 6>& du,
                   Eigen::Matrix<double, kEnvelopeRows, 1>& lb,
                   Eigen::Matrix<double, kEnvelopeRows, 1>& ub) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  dx.setZero();
  du.setZero();
  lb.setConstant(-inf);
  ub.setConstant(inf);
  const int n = env.n_units;
  const EnvelopeOptions& o = env.options;
  for (int i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const Eigen::Matrix<double, 2, 6>& M = env.M[s];
    const Eigen::Vector2d x = M * w_bar;  // (f_l, f_v) of unit i at the linearisation point
    const double T = x.norm();
    const double Tmax = env.thrust_max_N[s];
    // Direction of the tangent half-plane: the predicted thrust direction; a unit with no
    // thrust at the linearisation point takes its tilt-plane vertical (α = 0) or, locked,
    // its fixed direction.
    Eigen::Vector2d e(0.0, 1.0);
    if (!env.tilt_locked[s] && T > 1e-6 * Tmax) e = x / T;
    if (env.tilt_locked[s]) e = Eigen::Vector2d(0.0, x(1) >= 0.0 ? 1.0 : -1.0);
    const double et = e.dot(x);
    if (has_x) {
      dx.row(i) = e.transpose() * M;
      ub(i) = (1.0 - o.thrust_margin) * Tmax - et;
      // Idle: the half-plane e·x ≥ T_idle (inner to the non-convex |x| ≥ T_idle). No idle
      // row when the idle thrust is 0: e·x ≥ 0 would forbid the thrust to pass through zero.
      if (env.thrust_idle_N[s] > 0.0) lb(i) = env.thrust_idle_N[s] - et;
    }
    if (has_u && !env.tilt_locked[s] && T >= o.tilt_row_min_thrust * Tmax) {
      // α̇ = (ḟ_l f_v − f_l ḟ_v)/T² = n·ẋ / T with n = (f_v, −f_l)/T (eq. 8), ẋ = M ẇ.
      const Eigen::Vector2d nrm(e(1), -e(0));
      const int r = n + i;
      du.row(r) = nrm.transpose() * M;
      const double lim = (1.0 - o.tilt_rate_margin) * env.tilt_rate_max_rad_s * T;
      const double now = du.row(r).dot(u_bar);
      ub(r) = lim - now;
      lb(r) = -lim - now;
    }
  }
}

}  // namespace omav::nmpc
