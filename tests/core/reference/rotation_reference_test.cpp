#include "core/reference/rotation_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

// The config's `flip`: 360° about body y from t = 1 s within 4 s, hovering at 1 m.
RotationReferenceParams flip() {
  RotationReferenceParams p;
  p.p_W_m = Vec3(0.0, 0.0, 1.0);
  p.axis_B = Vec3(0.0, 1.0, 0.0);
  p.angle_rad = 2.0 * M_PI;
  p.start_s = 1.0;
  p.rotation_time_s = 4.0;
  return p;
}

constexpr double kH = 1e-4;  // central differences: truncation ~h² f''' / 6

TEST(RotationReference, BodyRateAndItsDerivativesMatchFiniteDifferencesThroughNinetyDegreesPitch) {
  const RotationReference ref(flip());
  // 2.0 s: θ ≈ 0.84 rad; 2.56 s: θ ≈ π/2 (gravity along the body x axis, the ZYX chart's
  // singularity); 3.0 s: θ = π (upside down); 3.44 s: ≈ 3π/2; the ends 1 s and 5 s.
  for (double t : {1.0 + 1e-3, 2.0, 2.56, 3.0, 3.44, 4.5, 5.0 - 1e-3}) {
    const auto a = ref.evaluate(t - kH), b = ref.evaluate(t), c = ref.evaluate(t + kH);
    // q(t+h) = q(t) ⊗ Exp(ω h)  ⇒  ω ≈ Log(q⁻¹(t−h) ⊗ q(t+h)) / 2h.
    const Vec3 w_fd = quat_log(a.q_WB.conjugate() * c.q_WB) / (2 * kH);
    EXPECT_LT((w_fd - b.w_B_rad_s).norm(), 1e-7) << t;
    EXPECT_LT(((c.w_B_rad_s - a.w_B_rad_s) / (2 * kH) - b.wdot_B_rad_s2).norm(), 1e-6) << t;
    EXPECT_LT(((c.wdot_B_rad_s2 - a.wdot_B_rad_s2) / (2 * kH) - b.wddot_B_rad_s3).norm(), 1e-5) << t;
    EXPECT_EQ((b.p_W_m - Vec3(0.0, 0.0, 1.0)).norm(), 0.0) << t;
    EXPECT_EQ(b.v_W_m_s.norm() + b.a_W_m_s2.norm() + b.j_W_m_s3.norm(), 0.0) << t;
  }
}

TEST(RotationReference, ProfileHasTheHandDerivedMidpointAndEndValues) {
  const RotationReferenceParams p = flip();
  const RotationReference ref(p);
  // Midpoint x = ½: σ = 35/16 − 84/32 + 70/64 − 20/128 = 0.5, σ' = 140/8 − 420/16 + 420/32 −
  // 140/64 = 2.1875, σ'' = 420/4 − 1680/8 + 2100/16 − 840/32 = 0 (inflection), σ''' = 840/2 −
  // 5040/4 + 8400/8 − 4200/16 = −52.5.
  const ReferencePoint m = ref.evaluate(3.0);
  const double T = p.rotation_time_s;
  EXPECT_NEAR(m.w_B_rad_s.y(), 2.0 * M_PI * 2.1875 / T, 1e-12);
  EXPECT_NEAR(m.wdot_B_rad_s2.norm(), 0.0, 1e-9);
  EXPECT_NEAR(m.wddot_B_rad_s3.y(), -2.0 * M_PI * 52.5 / (T * T * T), 1e-9);
  // Upside down at the midpoint: body z points down.
  EXPECT_NEAR((m.q_WB * Vec3::UnitZ() - Vec3(0.0, 0.0, -1.0)).norm(), 0.0, 1e-12);
  // Rest before and after, the full turn brings the attitude back (q = −1 is the same rotation).
  for (double t : {0.0, 0.999, 5.0, 7.0}) {
    const ReferencePoint r = ref.evaluate(t);
    EXPECT_NEAR(quat_log(r.q_WB).norm(), 0.0, 1e-12) << t;
    EXPECT_EQ(r.w_B_rad_s.norm() + r.wdot_B_rad_s2.norm() + r.wddot_B_rad_s3.norm(), 0.0) << t;
  }
  // A quarter-turn variant (hover-90) holds 90° of pitch: body x points down.
  RotationReferenceParams h = p;
  h.angle_rad = M_PI / 2.0;
  const ReferencePoint e = RotationReference(h).evaluate(6.0);
  EXPECT_NEAR((e.q_WB * Vec3::UnitX() - Vec3(0.0, 0.0, -1.0)).norm(), 0.0, 1e-12);
}

TEST(RotationReference, AttitudeIsContinuousThroughTheWholeTurn) {
  // No chart jumps: consecutive samples 1 ms apart differ by at most the peak rate × 1 ms.
  const RotationReference ref(flip());
  const double w_peak = 2.0 * M_PI * 2.1875 / 4.0;
  ReferencePoint prev = ref.evaluate(0.0);
  for (int i = 1; i <= 6000; ++i) {
    const ReferencePoint r = ref.evaluate(i * 1e-3);
    ASSERT_LE(quat_log(prev.q_WB.conjugate() * r.q_WB).norm(), w_peak * 1e-3 * (1.0 + 1e-6)) << i;
    prev = r;
  }
}

TEST(RotationReference, EvaluateDoesNotAllocate) {
  const RotationReference ref(flip());
  test::HeapGuard c;
  double acc = 0.0;
  for (int i = 0; i < 100; ++i) acc += ref.evaluate(0.05 * i).w_B_rad_s.y();
  EXPECT_EQ(c.count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
