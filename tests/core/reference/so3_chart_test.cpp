#include "core/reference/so3_chart.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/reference/stencil_weights.hpp"

namespace omav {
namespace {

// A chart motion φ(t) = φ₀ + φ₁ t + φ₂ t² + φ₃ t³ + φ₄ t⁴ (rad), evaluated with its derivatives.
struct PolyChart {
  Vec3 c[5];
  Vec3 at(double t, int d) const {
    Vec3 r = Vec3::Zero();
    for (int k = d; k < 5; ++k) {
      double f = 1.0;
      for (int i = 0; i < d; ++i) f *= k - i;
      r += f * std::pow(t, k - d) * c[k];
    }
    return r;
  }
  so3::ChartRates rates(double t) const { return {at(t, 1), at(t, 2), at(t, 3)}; }
  Quat q(double t) const { return quat_exp(at(t, 0)); }
};

PolyChart random_chart(std::mt19937& g, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  PolyChart p;
  for (auto& c : p.c) c = Vec3(u(g), u(g), u(g));
  return p;
}

TEST(So3Chart, ExpMatchesTheClosedFormUpToTwoPi) {
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Vec3 axis(u(g), u(g), u(g));
    const double angle = 6.2 * std::abs(u(g));
    const Vec3 phi = angle * axis.normalized();
    const Quat a = so3::chart_exp(phi), b = quat_exp(phi);
    EXPECT_LT((a.coeffs() - b.coeffs()).norm(), 1e-14) << angle;
  }
  EXPECT_NEAR(so3::chart_exp(Vec3::Zero()).w(), 1.0, 0.0);
}

// ω from the quaternion alone: q(t+h) = q(t−h) ⊗ Exp(2h ω(t) + O(h³)).
TEST(So3Chart, BodyRatesAreTheDerivativesOfTheChartMotion) {
  std::mt19937 g(5);
  constexpr double h = 1e-4;
  for (int trial = 0; trial < 50; ++trial) {
    const PolyChart p = random_chart(g, 0.8);
    for (double t : {0.0, 0.3, 0.7}) {
      const so3::BodyRates b = so3::body_rates(p.at(t, 0), p.rates(t));
      const so3::BodyRates bm = so3::body_rates(p.at(t - h, 0), p.rates(t - h));
      const so3::BodyRates bp = so3::body_rates(p.at(t + h, 0), p.rates(t + h));
      const Vec3 w_fd = quat_log(p.q(t - h).conjugate() * p.q(t + h)) / (2 * h);
      EXPECT_LT((w_fd - b.w_B_rad_s).norm(), 1e-6 * (1 + b.w_B_rad_s.norm())) << trial << " t=" << t;
      const Vec3 wd_fd = (bp.w_B_rad_s - bm.w_B_rad_s) / (2 * h);
      EXPECT_LT((wd_fd - b.wdot_B_rad_s2).norm(), 1e-6 * (1 + b.wdot_B_rad_s2.norm())) << trial;
      const Vec3 wdd_fd = (bp.wdot_B_rad_s2 - bm.wdot_B_rad_s2) / (2 * h);
      EXPECT_LT((wdd_fd - b.wddot_B_rad_s3).norm(), 1e-5 * (1 + b.wddot_B_rad_s3.norm())) << trial;
    }
  }
}

TEST(So3Chart, AtTheChartOriginTheBodyRateIsTheChartRate) {
  // J_r(0) = I: ω = φ̇ exactly; ω̇ = φ̈ (the φ̇ × φ̇ term vanishes).
  const so3::ChartRates r{Vec3(0.3, -1.0, 2.0), Vec3(1.0, 0.5, -0.2), Vec3(0.0, 3.0, 1.0)};
  const so3::BodyRates b = so3::body_rates(Vec3::Zero(), r);
  EXPECT_LT((b.w_B_rad_s - r.d1).norm(), 1e-15);
  EXPECT_LT((b.wdot_B_rad_s2 - r.d2).norm(), 1e-14);
}

TEST(So3Chart, ChartRatesInvertBodyRates) {
  std::mt19937 g(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 phi = 2.5 * Vec3(u(g), u(g), u(g)) / std::sqrt(3.0);  // |φ| up to 2.5 rad
    so3::BodyRates b{Vec3(u(g), u(g), u(g)) * 3.0, Vec3(u(g), u(g), u(g)) * 10.0, Vec3(u(g), u(g), u(g)) * 50.0};
    const so3::BodyRates back = so3::body_rates(phi, so3::chart_rates(phi, b));
    EXPECT_LT((back.w_B_rad_s - b.w_B_rad_s).norm(), 1e-12) << k;
    EXPECT_LT((back.wdot_B_rad_s2 - b.wdot_B_rad_s2).norm(), 1e-11) << k;
    EXPECT_LT((back.wddot_B_rad_s3 - b.wddot_B_rad_s3).norm(), 1e-10) << k;
  }
}

TEST(StencilWeights, DifferentiateQuarticsExactlyOnIrregularNodes) {
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), gap(0.01, 0.1);
  for (int trial = 0; trial < 100; ++trial) {
    double c[5];
    for (double& ci : c) ci = u(g);
    double x[5];
    x[0] = 0.0;
    for (int m = 1; m < 5; ++m) x[m] = x[m - 1] + gap(g);
    const double z = x[static_cast<std::size_t>(trial % 5)];  // at a node, as the trajectory uses it
    double w[kStencilMaxNodes][kStencilMaxOrder + 1];
    stencil_weights(z, x, 5, w);
    for (std::size_t k = 0; k <= 3; ++k) {
      double est = 0.0, exact = 0.0;
      for (std::size_t m = 0; m < 5; ++m) {
        double f = 0.0;
        for (int i = 4; i >= 0; --i) f = f * x[m] + c[i];
        est += w[m][k] * f;
      }
      for (std::size_t i = k; i < 5; ++i) {  // k-th derivative of Σ c_i z^i
        double fall = 1.0;
        for (std::size_t j = 0; j < k; ++j) fall *= static_cast<double>(i - j);
        exact += c[i] * fall * std::pow(z, static_cast<double>(i - k));
      }
      EXPECT_NEAR(est, exact, 1e-8 * (1 + std::abs(exact))) << trial << " order " << k;
    }
  }
}

}  // namespace
}  // namespace omav
