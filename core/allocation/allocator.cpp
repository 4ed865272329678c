#include "core/allocation/allocator.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace omav {

namespace {
constexpr double kRankTol = 1e-9;
bool finite(const Vec6& v) noexcept { return v.allFinite(); }
}  // namespace

Allocator::Allocator(const PlatformGeometry& geometry) : g_(geometry), A_(allocation_matrix(geometry)) {
  Eigen::JacobiSVD<AllocMatrix> svd(A_, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  if (s.size() < 6 || s(5) < kRankTol * std::max(1.0, s(0)))
    throw std::invalid_argument("allocation matrix has rank < 6: the geometry cannot produce every wrench");
  sigma_min_ = s(5);
  // A⁺ = V Σ⁻¹ Uᵀ (full row rank: exactly A ᵀ(AAᵀ)⁻¹).
  A_pinv_ = svd.matrixV() * s.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  for (int i = 0; i < g_.n_units; ++i) {
    const TiltUnit& u = g_.units[static_cast<std::size_t>(i)];
    const double w = g_.rotor.speed_max_rad_s;
    unit_thrust_max_N_[i] = static_cast<double>(u.rotors) * g_.rotor.thrust_coeff_N_s2 * w * w;
    prev_tilt_rad_[static_cast<std::size_t>(i)] = u.tilt_locked ? u.locked_angle_rad : 0.0;
  }
}

Allocator::Allocator(const PlatformGeometry& geometry, const AllocationParams& params) : Allocator(geometry) {
  method_ = params.method;
  if (method_ == AllocationMethod::kMinPower) min_power_.emplace(g_, A_, params.min_power);
}

void Allocator::set_previous_tilt(const std::array<double, kMaxTiltUnits>& tilt_rad) noexcept {
  prev_tilt_rad_ = tilt_rad;
}

double Allocator::saturation_scale(const AllocVector& X) const noexcept {
  double scale = 1.0;
  int c = 0;
  for (int i = 0; i < g_.n_units; ++i) {
    const TiltUnit& u = g_.units[static_cast<std::size_t>(i)];
    const double T = u.tilt_locked ? std::abs(X(c)) : std::hypot(X(c), X(c + 1));
    c += u.tilt_locked ? 1 : 2;
    if (T > unit_thrust_max_N_[i]) scale = std::min(scale, unit_thrust_max_N_[i] / T);
  }
  return scale;
}

bool Allocator::allocate(const Wrench& w_in, const Vec6& wdot, AllocationResult& out) noexcept {
  const Vec6 w = w_in.stacked();
  if (!finite(w)) return false;
  const Vec6 wd = finite(wdot) ? wdot : Vec6::Zero();

  const AllocVector X0 = A_pinv_ * w;  // (7)
  AllocVector Xdot = A_pinv_ * wd;      // (8)
  AllocVector X = X0;
  if (min_power_) {
    AllocVector step(X0.size());
    if (min_power_->solve(X0, X, step)) {
      Xdot += step / min_power_->params().period_s;  // the null-space motion's rate
    } else {
      ++min_power_fallbacks_;
    }
  }

  // Saturation: unit thrust is linear in w, so one scale keeps the wrench direction.
  double scale = saturation_scale(X);
  if (scale < 1.0 && min_power_) {
    // The null space did not keep every unit under its maximum: of the two solutions the one
    // that needs the smaller reduction (the pseudo-inverse's is the documented behaviour).
    const double scale_pinv = saturation_scale(X0);
    if (scale_pinv > scale) {
      ++min_power_fallbacks_;
      X = X0;
      Xdot = A_pinv_ * wd;
      scale = scale_pinv;
    }
  }
  out.saturated = scale < 1.0;
  out.scale = scale;
  if (out.saturated) X *= scale;

  const double kf = g_.rotor.thrust_coeff_N_s2;
  const double w_min = g_.rotor.speed_min_rad_s;
  out.below_idle = false;
  out.rotor_power_W = 0.0;
  int c = 0;
  int r = 0;
  for (int i = 0; i < g_.n_units; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const TiltUnit& u = g_.units[ui];
    double T = 0.0;
    if (u.tilt_locked) {
      T = X(c) > 0.0 ? X(c) : 0.0;  // a fixed rotor cannot push backwards
      if (X(c) < 0.0) out.below_idle = true;
      out.tilt_rad[ui] = u.locked_angle_rad;
      out.tilt_rate_rad_s[ui] = 0.0;
      c += 1;
    } else {
      const double fl = X(c), fv = X(c + 1);
      T = std::hypot(fl, fv);
      if (T > kHoldThrust_N) {
        const double alpha = std::atan2(fl, fv);  // (7)
        // Full rotation: the equivalent angle nearest the previous command.
        out.tilt_rad[ui] = prev_tilt_rad_[ui] + wrap_pi(alpha - prev_tilt_rad_[ui]);
        out.tilt_rate_rad_s[ui] = (Xdot(c) * fv - fl * Xdot(c + 1)) / (T * T);  // (8)
      } else {
        out.tilt_rad[ui] = prev_tilt_rad_[ui];  // direction undefined: hold
        out.tilt_rate_rad_s[ui] = 0.0;
      }
      c += 2;
    }
    prev_tilt_rad_[ui] = out.tilt_rad[ui];
    out.unit_thrust_N[ui] = T;
    const double T_rotor = T / static_cast<double>(u.rotors);
    double speed = std::sqrt(T_rotor / kf);  // T_rotor = k_f ω²
    if (speed < w_min) {
      out.below_idle = true;
      speed = w_min;
    }
    if (speed > g_.rotor.speed_max_rad_s) speed = g_.rotor.speed_max_rad_s;  // rounding only
    for (int j = 0; j < u.rotors; ++j) out.rotor_speed_rad_s[static_cast<std::size_t>(r++)] = speed;
    out.rotor_power_W += static_cast<double>(u.rotors) * g_.rotor.drag_coeff_Nm_s2 * speed * speed * speed;
  }
  out.wrench_achieved = forward(g_, out.tilt_rad.data(), out.rotor_speed_rad_s.data());
  return true;
}

Wrench Allocator::forward(const PlatformGeometry& g, const double* tilt_rad,
                          const double* rotor_speed_rad_s) noexcept {
  Wrench w;
  int r = 0;
  for (int i = 0; i < g.n_units; ++i) {
    const TiltUnit& u = g.units[static_cast<std::size_t>(i)];
    const Vec3 d = unit_thrust_direction(u, tilt_rad[i]);
    for (int j = 0; j < u.rotors; ++j) {
      const double om = rotor_speed_rad_s[r++];
      const double thrust = g.rotor.thrust_coeff_N_s2 * om * om;
      const double drag = g.rotor.drag_coeff_Nm_s2 * om * om;
      w.f_B_N += thrust * d;
      w.tau_B_Nm += u.position_B_m.cross(thrust * d) -
                    static_cast<double>(u.spin[static_cast<std::size_t>(j)]) * drag * d;
    }
  }
  return w;
}

}  // namespace omav
