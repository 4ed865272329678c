#include "core/reference/blended_reference.hpp"

#include <gtest/gtest.h>

#include "core/reference/harmonic_reference.hpp"
#include "tests/support/reference_checks.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

HarmonicReferenceParams figure8() {  // config/omav.yaml scenarios.figure8
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return p;
}

// A different trajectory, offset in position and attitude, started without a ramp: at the
// switch it differs from the figure eight in every field.
HarmonicReferenceParams other() {
  HarmonicReferenceParams p;
  p.ramp_s = 0.0;
  p.position_m[0] = {0.3, 0.6, 7.0};
  p.position_m[1] = {-0.2, 0.8, 6.0};
  p.position_m[2] = {1.3, 0.2, 4.0};
  p.euler_rad[0] = {1.0, 0.5, 6.0};
  p.euler_rad[1] = {0.1, 0.2, 3.0};
  p.euler_rad[2] = {-0.1, 0.3, 3.5};
  return p;
}

constexpr double kSwitch_s = 7.4;

TEST(BlendedReference, EqualsTheOldSampleAtTheSwitchAndTheNewOneAfterTheBlend) {
  const HarmonicReference old_ref(figure8()), next(other());
  const ReferencePoint old_at = old_ref.evaluate(kSwitch_s);
  BlendedReference b;
  b.set(old_at, next, kSwitch_s, 1.5);
  // At the switch: every value and derivative of the old reference (so p, v, a and the
  // feed-forward wrench, which is a function of the sample, do not jump).
  test::expect_same_point(b.evaluate(kSwitch_s), old_at, 1e-9, "switch");
  // The old and new samples really differ there (the test would be vacuous otherwise).
  const ReferencePoint n = next.evaluate(kSwitch_s);
  EXPECT_GT((n.p_W_m - old_at.p_W_m).norm(), 0.1);
  EXPECT_GT((n.v_W_m_s - old_at.v_W_m_s).norm(), 0.1);
  EXPECT_GT((n.a_W_m_s2 - old_at.a_W_m_s2).norm(), 0.1);
  EXPECT_GT(n.q_WB.angularDistance(old_at.q_WB), 0.3);
  EXPECT_GT((n.w_B_rad_s - old_at.w_B_rad_s).norm(), 0.1);
  EXPECT_GT((n.wdot_B_rad_s2 - old_at.wdot_B_rad_s2).norm(), 0.1);
  // Right of the switch the derivatives continue (the values at t_s are one-sided limits).
  const double e = 1e-8;
  test::expect_same_point(b.evaluate(kSwitch_s + e), old_ref.evaluate(kSwitch_s + e), 1e-5, "t_s+");
  const WrenchDemand w0 = wrench_demand(test::omav_model(), old_at);
  const WrenchDemand w1 = wrench_demand(test::omav_model(), b.evaluate(kSwitch_s + e));
  EXPECT_LT((w0.f_B_N - w1.f_B_N).norm(), 1e-5);
  EXPECT_LT((w0.tau_B_Nm - w1.tau_B_Nm).norm(), 1e-5);
  // After the blend: the new reference exactly.
  for (double t : {kSwitch_s + 1.5, kSwitch_s + 1.5001, kSwitch_s + 4.0})
    test::expect_same_point(b.evaluate(t), next.evaluate(t), 1e-12, "after");
  EXPECT_NEAR(b.end_s(), kSwitch_s + 1.5, 1e-12);
}

TEST(BlendedReference, EveryDerivativeMatchesFiniteDifferences) {
  const HarmonicReference old_ref(figure8()), next(other());
  BlendedReference b;
  b.set(old_ref.evaluate(kSwitch_s), next, kSwitch_s, 1.5);
  double largest = 0.0;
  for (double t = kSwitch_s + 0.01; t < kSwitch_s + 2.0; t += 0.0917)
    largest = std::max(largest, test::expect_consistent(b, t));
  EXPECT_GT(largest, 1.0);
}

TEST(BlendedReference, PlannedBlendStaysInsideTheBoundsAndIsMinimal) {
  const HarmonicReference old_ref(figure8()), next(other());
  const ReferencePoint old_at = old_ref.evaluate(kSwitch_s);
  BlendedReference b;
  const ReferencePlan plan = b.plan(old_at, next, kSwitch_s, test::omav_model(),
                                    test::omav_bounds(), ReferencePlanParams{});
  ASSERT_TRUE(plan.ok()) << bound_kind_name(plan.worst.kind) << " " << plan.worst.ratio;
  std::printf("blend onto the other trajectory: %.4f s\n", plan.duration_s);
  test::expect_same_point(b.evaluate(kSwitch_s), old_at, 1e-9, "switch");
  EXPECT_LT(test::independent_worst_ratio(b, kSwitch_s, b.end_s(), 1e-3, test::omav_model(),
                                          test::omav_bounds(), 0.8),
            1.005);
  BlendedReference shorter;
  shorter.set(old_at, next, kSwitch_s, 0.95 * plan.duration_s);
  EXPECT_GT(test::independent_worst_ratio(shorter, kSwitch_s, shorter.end_s(), 1e-3,
                                          test::omav_model(), test::omav_bounds(), 0.8),
            1.0);
}

TEST(BlendedReference, SetAndEvaluateDoNotAllocate) {
  const HarmonicReference old_ref(figure8()), next(other());
  BlendedReference b;
  double acc = 0.0;
  test::HeapGuard guard;
  const ReferencePlan plan = b.plan(old_ref.evaluate(kSwitch_s), next, kSwitch_s,
                                    test::omav_model(), test::omav_bounds(), ReferencePlanParams{});
  for (int k = 0; k < 300; ++k) acc += b.evaluate(kSwitch_s + 0.01 * k).p_W_m.x();
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(plan.ok());
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
