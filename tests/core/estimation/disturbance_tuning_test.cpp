#include "core/estimation/disturbance_tuning.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>

namespace omav {
namespace {

// Independent check: iterate the DISCRETE Riccati recursion of the per-axis model
// x = [v, a_Δ], v̇ = a_Δ + w_a, ȧ_Δ = w_Δ, y = v + n at rate f to steady state, and read the
// slowest closed-loop mode from the eigenvalues of (I − K H) F: s = ln(λ)·f.
double slowest_time_constant(double q_w, double q_d, double sigma_y, double f) {
  const double h = 1.0 / f;
  Eigen::Matrix2d F;
  F << 1.0, h, 0.0, 1.0;
  Eigen::Matrix2d Q;  // exact discretisation of the white noises
  Q << q_w * h + q_d * h * h * h / 3.0, q_d * h * h / 2.0, q_d * h * h / 2.0, q_d * h;
  const Eigen::RowVector2d H(1.0, 0.0);
  const double R = sigma_y * sigma_y;
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  Eigen::Vector2d K = Eigen::Vector2d::Zero();
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Matrix2d Pp = F * P * F.transpose() + Q;
    K = Pp * H.transpose() / (H * Pp * H.transpose() + R);
    P = (Eigen::Matrix2d::Identity() - K * H) * Pp;
  }
  const Eigen::Matrix2d Acl = (Eigen::Matrix2d::Identity() - K * H) * F;
  const Eigen::EigenSolver<Eigen::Matrix2d> es(Acl);
  double slowest = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double re = std::log(std::abs(es.eigenvalues()(i))) * f;  // Re(s)
    slowest = std::max(slowest, -1.0 / re);
  }
  return slowest;
}

TEST(DisturbanceTuning, SlowestFilterModeHasTheRequestedTimeConstant) {
  const double f = 200.0, sigma_v = 0.02;
  const double r = sigma_v * sigma_v / f;
  // Both branches: no white noise (ζ = 1/√2), moderate and strong white noise (overdamped).
  for (double q_w : {0.0, 1e-4, 2.5e-3, 1e-2}) {
    for (double tau : {0.1, 0.25, 0.5, 1.0}) {
      const double q_d = disturbance_psd_for_time_constant(tau, q_w, r);
      const double got = slowest_time_constant(q_w, q_d, sigma_v, f);
      EXPECT_NEAR(got, tau, 0.04 * tau) << "q_w " << q_w << " tau " << tau;
    }
  }
}

TEST(DisturbanceTuning, BranchesMeetContinuously) {
  const double r = 2e-6, q_w = 2.5e-3, c = q_w / r;
  const double tau_switch = 1.0 / std::sqrt(0.5 * c);
  EXPECT_NEAR(disturbance_psd_for_time_constant(tau_switch * (1 + 1e-9), q_w, r),
              disturbance_psd_for_time_constant(tau_switch * (1 - 1e-9), q_w, r),
              1e-6 * disturbance_psd_for_time_constant(tau_switch, q_w, r));
}

}  // namespace
}  // namespace omav
