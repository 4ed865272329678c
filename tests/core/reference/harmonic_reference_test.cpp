#include "core/reference/harmonic_reference.hpp"

#include <gtest/gtest.h>

#include "core/reference/phase_ramp.hpp"
#include "core/reference/step_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

// The project's standard figure eight (issue 2).
HarmonicReferenceParams figure8() {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};  // yaw
  p.euler_rad[1] = {0.0, 0.2, 4.0};   // pitch
  p.euler_rad[2] = {0.0, 0.2, 5.0};   // roll
  return p;
}

// Central differences with h = 1e-4: truncation error ~h² f''' / 6 ≈ 1e-8 here.
constexpr double kH = 1e-4;

TEST(HarmonicReference, VelocityAccelerationAndJerkMatchFiniteDifferences) {
  const HarmonicReference ref(figure8());
  for (double t : {0.5, 1.7, 2.9, 3.0, 4.2, 7.7, 13.1, 25.0}) {
    const auto a = ref.evaluate(t - kH), b = ref.evaluate(t), c = ref.evaluate(t + kH);
    EXPECT_LT(((c.p_W_m - a.p_W_m) / (2 * kH) - b.v_W_m_s).norm(), 1e-7) << t;
    EXPECT_LT(((c.v_W_m_s - a.v_W_m_s) / (2 * kH) - b.a_W_m_s2).norm(), 1e-7) << t;
    // s(t) is C³ at the end of the ramp (t = 3): jerk is continuous but not differentiable
    // there, so the central difference of a is only first-order accurate at that point.
    const double tol_jerk = (t == 3.0) ? 1e-4 : 1e-6;
    EXPECT_LT(((c.a_W_m_s2 - a.a_W_m_s2) / (2 * kH) - b.j_W_m_s3).norm(), tol_jerk) << t;
  }
}

TEST(HarmonicReference, BodyRateMatchesFiniteDifferenceOfQuaternion) {
  const HarmonicReference ref(figure8());
  for (double t : {0.5, 2.2, 3.5, 6.1, 12.0, 19.9}) {
    const auto a = ref.evaluate(t - kH), b = ref.evaluate(t), c = ref.evaluate(t + kH);
    // Body rate: q(t+h) = q(t) ⊗ exp(ω h)  ⇒  ω ≈ log(q⁻¹(t−h) ⊗ q(t+h)) / 2h.
    const Vec3 w_fd = quat_log(a.q_WB.conjugate() * c.q_WB) / (2 * kH);
    EXPECT_LT((w_fd - b.w_B_rad_s).norm(), 1e-7) << t;
    EXPECT_LT(((c.w_B_rad_s - a.w_B_rad_s) / (2 * kH) - b.wdot_B_rad_s2).norm(), 1e-7) << t;
    EXPECT_LT(((c.wdot_B_rad_s2 - a.wdot_B_rad_s2) / (2 * kH) - b.wddot_B_rad_s3).norm(), 1e-6) << t;
  }
}

TEST(HarmonicReference, FigureEightFollowsTheStandardFormulasAfterTheRamp) {
  const HarmonicReference ref(figure8());
  const double t = 9.0, s = 1.5 + (t - 3.0);  // phase after a 3 s ramp
  const auto r = ref.evaluate(t);
  EXPECT_NEAR(r.p_W_m.x(), 1.0 * std::sin(2 * M_PI * s / 10), 1e-12);
  EXPECT_NEAR(r.p_W_m.y(), 0.5 * std::sin(4 * M_PI * s / 10), 1e-12);
  EXPECT_NEAR(r.p_W_m.z(), 1.0, 1e-12);
  const Vec3 e = euler_zyx(r.q_WB);
  EXPECT_NEAR(e(0), 0.3 * std::sin(2 * M_PI * s / 10), 1e-12);
  EXPECT_NEAR(e(1), 0.2 * std::sin(2 * M_PI * s / 4), 1e-12);
  EXPECT_NEAR(e(2), 0.2 * std::sin(2 * M_PI * s / 5), 1e-12);
}

TEST(HarmonicReference, StartsFromHover) {
  const HarmonicReference ref(figure8());
  const auto r = ref.evaluate(0.0);
  EXPECT_NEAR(r.v_W_m_s.norm() + r.a_W_m_s2.norm() + r.w_B_rad_s.norm() + r.wdot_B_rad_s2.norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.p_W_m - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(PhaseRamp, IsContinuousAtTheEndOfTheRamp) {
  const auto a = phase_ramp(3.0 - 1e-9, 3.0), b = phase_ramp(3.0 + 1e-9, 3.0);
  for (std::size_t k = 0; k <= 2; ++k) EXPECT_NEAR(a.derivative(k), b.derivative(k), 1e-7) << k;
  EXPECT_NEAR(b.derivative(0), 1.5, 1e-8);
  EXPECT_NEAR(b.derivative(1), 1.0, 1e-8);
}

TEST(StepReference, StepsAtTheConfiguredTimes) {
  StepReference ref(StepReferenceParams{});
  EXPECT_NEAR(ref.evaluate(0.9).p_W_m.x(), 0.0, 1e-15);
  EXPECT_NEAR(ref.evaluate(1.0).p_W_m.x(), 0.5, 1e-15);
  EXPECT_NEAR(euler_zyx(ref.evaluate(4.0).q_WB)(0), 0.3, 1e-12);
}

TEST(HarmonicReference, EvaluateDoesNotAllocate) {
  const HarmonicReference ref(figure8());
  test::HeapGuard guard;
  double acc = 0.0;
  for (int k = 0; k < 100; ++k) acc += ref.evaluate(0.1 * k).p_W_m.x();
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
