#include "core/allocation/min_power_allocation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omav {

namespace {
constexpr double kArmijo = 1e-4;
constexpr int kMaxHalvings = 12;
constexpr double kGradTol = 1e-10;  // ‖Nᵀ∇J‖ below which z is optimal [N^{1/2}]
constexpr double kHoldThrust_N = 1e-3;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("min_power allocation: ") + what);
}
}  // namespace

MinPowerAllocation::MinPowerAllocation(const PlatformGeometry& g, const AllocMatrix& A,
                                       const MinPowerParams& p)
    : g_(g), p_(p) {
  require(p.newton_iterations >= 1 && p.newton_iterations <= 50, "newton_iterations must be in [1, 50]");
  require(p.smoothing_N > 0.0 && p.smoothing_N <= 10.0, "smoothing_N must be in (0, 10] N");
  require(p.thrust_cap_fraction > 0.0 && p.thrust_cap_fraction <= 1.0, "thrust_cap_fraction must be in (0, 1]");
  require(p.thrust_floor_fraction >= 0.0 && p.thrust_floor_fraction < p.thrust_cap_fraction,
          "thrust_floor_fraction must be in [0, thrust_cap_fraction)");
  require(p.cap_penalty_1_N > 0.0 && std::isfinite(p.cap_penalty_1_N), "cap_penalty_1_N must be > 0");
  require(p.null_tilt_rate_fraction > 0.0 && p.null_tilt_rate_fraction <= 1.0,
          "null_tilt_rate_fraction must be in (0, 1]");
  require(p.period_s > 0.0 && p.period_s <= 1.0, "period_s must be in (0, 1] s");
  const int m = static_cast<int>(A.cols());
  require(m > 6, "the geometry has no null space (6 columns or fewer): nothing to optimise");
  // N: the right singular vectors beyond the rank (orthonormal, A N = 0).
  Eigen::JacobiSVD<AllocMatrix> svd(A, Eigen::ComputeFullV);
  N_ = svd.matrixV().rightCols(m - 6);
  z_ = NullVector::Zero(m - 6);
  int c = 0;
  for (int i = 0; i < g_.n_units; ++i) {
    const TiltUnit& u = g_.units[static_cast<std::size_t>(i)];
    col_[i] = c;
    c += u.tilt_locked ? 1 : 2;
    weight_[i] = 1.0 / std::sqrt(static_cast<double>(u.rotors));
    const double w = g_.rotor.speed_max_rad_s;
    const double unit_max_N = static_cast<double>(u.rotors) * g_.rotor.thrust_coeff_N_s2 * w * w;
    cap_N_[i] = p.thrust_cap_fraction * unit_max_N;
    floor_N_[i] = p.thrust_floor_fraction * unit_max_N;
    floor_now_N_[i] = floor_N_[i];
  }
}

double MinPowerAllocation::objective(const AllocVector& X, AllocVector* grad, AllocSquare* hess) const noexcept {
  const double eps2 = p_.smoothing_N * p_.smoothing_N;
  const double rho = p_.cap_penalty_1_N;
  const int m = static_cast<int>(X.size());
  if (grad) grad->setZero(m);
  if (hess) hess->setZero(m, m);
  double J = 0.0;
  for (int i = 0; i < g_.n_units; ++i) {
    const int c = col_[i];
    const double wi = weight_[i];
    if (g_.units[static_cast<std::size_t>(i)].tilt_locked) {
      const double x = X(c);
      const double s = x * x + eps2;
      const double s14 = std::pow(s, 0.25);
      J += wi * s / s14;  // s^{3/4}
      // ψ' = 3/2 s^{-1/4} x, ψ'' = 3/2 s^{-1/4} − 3/4 s^{-5/4} x²
      double g1 = wi * 1.5 * x / s14;
      double h1 = wi * (1.5 / s14 - 0.75 * x * x / (s * s14));
      // Penalties: negative thrust and thrust above the cap, ρ/2 (·)².
      if (x < 0.0) {
        J += 0.5 * rho * x * x;
        g1 += rho * x;
        h1 += rho;
      } else if (x > cap_N_[i]) {
        const double e = x - cap_N_[i];
        J += 0.5 * rho * e * e;
        g1 += rho * e;
        h1 += rho;
      }
      if (grad) (*grad)(c) = g1;
      if (hess) (*hess)(c, c) = h1;
      continue;
    }
    const Eigen::Vector2d x(X(c), X(c + 1));
    const double r2 = x.squaredNorm();
    const double s = r2 + eps2;
    const double s14 = std::pow(s, 0.25);
    J += wi * s / s14;  // s^{3/4}
    Eigen::Vector2d g2 = wi * 1.5 / s14 * x;
    Eigen::Matrix2d h2 = wi * (1.5 / s14 * Eigen::Matrix2d::Identity() - 0.75 / (s * s14) * x * x.transpose());
    const double r = std::sqrt(r2);
    if (r > cap_N_[i]) {
      const double e = r - cap_N_[i];
      const Eigen::Vector2d u = x / r;
      J += 0.5 * rho * e * e;
      g2 += rho * e * u;
      h2 += rho * (u * u.transpose() + e / r * (Eigen::Matrix2d::Identity() - u * u.transpose()));
    } else if (r < floor_now_N_[i] && r > kHoldThrust_N) {
      // Floor: ρ/2 (T_lo − r)². Not convex (r is); its Hessian is replaced by the radial part
      // ρ u uᵀ (Gauss-Newton), so Newton's matrix stays positive definite. hess_exact adds the
      // tangential term −ρ (T_lo − r)/r (I − u uᵀ) for the derivative tests.
      const double e = floor_now_N_[i] - r;
      const Eigen::Vector2d u = x / r;
      J += 0.5 * rho * e * e;
      g2 -= rho * e * u;
      h2 += rho * u * u.transpose();
      if (hess_exact_) h2 -= rho * e / r * (Eigen::Matrix2d::Identity() - u * u.transpose());
    }
    if (grad) grad->segment<2>(c) = g2;
    if (hess) hess->block<2, 2>(c, c) = h2;
  }
  return J;
}

bool MinPowerAllocation::solve(const AllocVector& X0, AllocVector& X, AllocVector& z_step) noexcept {
  const int m = static_cast<int>(X0.size());
  const int k = static_cast<int>(N_.cols());
  const NullVector z_prev = z_;
  NullVector z = z_;
  // The floor this tick: at most half the mean unit thrust the pseudo-inverse gives, so a small
  // total thrust (spin-up, touchdown) is not turned into units pushing against each other.
  {
    double mean_T = 0.0;
    for (int i = 0; i < g_.n_units; ++i) {
      const int c = col_[i];
      mean_T += g_.units[static_cast<std::size_t>(i)].tilt_locked ? std::abs(X0(c)) : std::hypot(X0(c), X0(c + 1));
    }
    mean_T /= static_cast<double>(g_.n_units);
    for (int i = 0; i < g_.n_units; ++i) floor_now_N_[i] = std::min(floor_N_[i], 0.5 * mean_T);
  }
  AllocVector gX(m);
  AllocSquare HX(m, m);
  X = X0 + N_ * z;
  double J = objective(X, &gX, &HX);
  for (int it = 0; it < p_.newton_iterations; ++it) {
    const NullVector g = N_.transpose() * gX;
    if (!(g.norm() > kGradTol)) break;  // optimal (or NaN: caught below)
    NullSquare H = N_.transpose() * HX * N_;
    H.diagonal().array() += 1e-12 * (1.0 + H.diagonal().cwiseAbs().maxCoeff());
    const Eigen::LDLT<NullSquare> ldlt(H);
    const NullVector dz = -ldlt.solve(g);
    const double slope = g.dot(dz);
    if (!(slope < 0.0)) break;  // not a descent direction (numerically flat)
    double t = 1.0;
    bool accepted = false;
    for (int h = 0; h < kMaxHalvings; ++h, t *= 0.5) {
      const AllocVector Xt = X0 + N_ * (z + t * dz);
      const double Jt = objective(Xt, nullptr, nullptr);
      if (Jt <= J + kArmijo * t * slope) {
        z += t * dz;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    X = X0 + N_ * z;
    J = objective(X, &gX, &HX);
  }

  // Rate limit of the null-space motion: the tilt change it alone causes this tick,
  // Δα_i = ∠(x_i(z_prev), x_i(z)) at this tick's X0, exactly (atan2 of cross and dot); the
  // step is shrunk until the largest is within the share (a few passes: Δα is nearly linear
  // in the step).
  const double max_step = p_.null_tilt_rate_fraction * g_.tilt_rate_limit_rad_s * p_.period_s;
  const AllocVector X_prev = X0 + N_ * z_prev;
  NullVector dz = z - z_prev;
  for (int pass = 0; pass < 4; ++pass) {
    X = X0 + N_ * (z_prev + dz);
    double worst = 0.0;
    for (int i = 0; i < g_.n_units; ++i) {
      if (g_.units[static_cast<std::size_t>(i)].tilt_locked) continue;
      const int c = col_[i];
      const double a_l = X_prev(c), a_v = X_prev(c + 1), b_l = X(c), b_v = X(c + 1);
      if (std::hypot(a_l, a_v) < kHoldThrust_N || std::hypot(b_l, b_v) < kHoldThrust_N) continue;
      const double dalpha = std::abs(std::atan2(a_v * b_l - a_l * b_v, a_l * b_l + a_v * b_v));
      if (dalpha > worst) worst = dalpha;
    }
    if (!(worst > max_step)) break;
    if (pass == 0) ++rate_limited_;
    dz *= 0.999 * max_step / worst;
  }
  z = z_prev + dz;
  const AllocVector dX = N_ * dz;
  X = X0 + N_ * z;
  if (!X.allFinite() || !z.allFinite()) {
    z_.setZero(k);
    X = X0;
    z_step.setZero(m);
    ++fallbacks_;
    return false;
  }
  z_ = z;
  z_step = dX;
  return true;
}

}  // namespace omav
