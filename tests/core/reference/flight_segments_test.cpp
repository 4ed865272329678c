// Takeoff, hold and land references (the segments of the flight modes, issue 12).
#include <gtest/gtest.h>

#include "core/reference/harmonic_reference.hpp"
#include "core/reference/hold_reference.hpp"
#include "core/reference/land_reference.hpp"
#include "core/reference/takeoff_reference.hpp"
#include "tests/support/reference_checks.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

ReferencePoint on_ground() {
  ReferencePoint r;
  r.p_W_m = Vec3(0.4, -0.3, 0.05);
  r.q_WB = quat_from_euler_zyx(0.7, 0.0, 0.0);
  return r;
}

TEST(HoldReference, IsConstantWithZeroDerivatives) {
  const HoldReference h(Vec3(1, 2, 3), quat_from_euler_zyx(0.3, 0.1, -0.2));
  for (double t : {-1.0, 0.0, 5.0, 1e4}) {
    const ReferencePoint r = h.evaluate(t);
    EXPECT_EQ(r.p_W_m, Vec3(1, 2, 3));
    EXPECT_LT(r.q_WB.angularDistance(quat_from_euler_zyx(0.3, 0.1, -0.2)), 1e-15);
    EXPECT_EQ(r.v_W_m_s.norm() + r.a_W_m_s2.norm() + r.j_W_m_s3.norm() + r.w_B_rad_s.norm() +
                  r.wdot_B_rad_s2.norm() + r.wddot_B_rad_s3.norm(),
              0.0);
  }
}

TEST(TakeoffReference, ClimbsByTheHeightWithinTheSpeedAndAccelerationLimits) {
  TakeoffParams tp;  // 0.5 m/s, 0.5 m/s²
  TakeoffReference r;
  const double t0 = 2.0;
  const ReferencePlan plan = r.plan(on_ground(), t0, 1.5, tp, test::omav_model(),
                                    test::omav_bounds(), ReferencePlanParams{});
  ASSERT_TRUE(plan.ok());
  test::expect_same_point(r.evaluate(t0), on_ground(), 1e-12, "start");
  test::expect_same_point(r.evaluate(t0 - 1.0), on_ground(), 1e-12, "before");
  double vmax = 0.0, amax = 0.0;
  for (double t = t0; t < r.end_s() + 1.0; t += 1e-3) {
    const ReferencePoint p = r.evaluate(t);
    vmax = std::max(vmax, std::fabs(p.v_W_m_s.z()));
    amax = std::max(amax, std::fabs(p.a_W_m_s2.z()));
    EXPECT_LT(p.v_W_m_s.head<2>().norm(), 1e-12);
    EXPECT_LT(p.q_WB.angularDistance(on_ground().q_WB), 1e-12);
  }
  EXPECT_LE(vmax, tp.climb_rate_m_s + 1e-9);
  EXPECT_GT(vmax, 0.99 * tp.climb_rate_m_s);  // 1.5 m is long enough to reach it
  EXPECT_LE(amax, tp.accel_m_s2 + 1e-9);
  EXPECT_GT(amax, 0.99 * tp.accel_m_s2);
  ReferencePoint top = on_ground();
  top.p_W_m.z() += 1.5;
  test::expect_same_point(r.evaluate(r.end_s()), top, 1e-12, "top");
  test::expect_same_point(r.evaluate(r.end_s() + 10.0), top, 1e-12, "after");
  // Duration: accelerate + cruise + decelerate = h/v + (15/8) v/a.
  EXPECT_NEAR(r.end_s() - t0, 1.5 / 0.5 + 1.875 * 0.5 / 0.5, 1e-12);
  double largest = 0.0;
  for (double t = t0 + 0.01; t < r.end_s(); t += 0.0731)
    largest = std::max(largest, test::expect_consistent(r, t));
  EXPECT_GT(largest, 0.1);
}

TEST(TakeoffReference, ShortClimbStaysBelowTheLimits) {
  TakeoffParams tp;
  tp.climb_rate_m_s = 1.0;
  tp.accel_m_s2 = 0.5;  // 0.3 m is too short to reach 1 m/s
  TakeoffReference r;
  ASSERT_TRUE(r.plan(on_ground(), 0.0, 0.3, tp, test::omav_model(), test::omav_bounds(), {}).ok());
  double vmax = 0.0, amax = 0.0;
  for (double t = 0.0; t < r.end_s(); t += 1e-3) {
    vmax = std::max(vmax, std::fabs(r.evaluate(t).v_W_m_s.z()));
    amax = std::max(amax, std::fabs(r.evaluate(t).a_W_m_s2.z()));
  }
  EXPECT_LT(vmax, 1.0);
  EXPECT_LE(amax, 0.5 + 1e-9);
  EXPECT_NEAR(r.evaluate(r.end_s()).p_W_m.z(), on_ground().p_W_m.z() + 0.3, 1e-12);
}

TEST(TakeoffReference, RefusesBadHeightsAndRates) {
  TakeoffReference r;
  TakeoffParams tp;
  EXPECT_EQ(r.plan(on_ground(), 0.0, -1.0, tp, test::omav_model(), test::omav_bounds(), {}).status,
            PlanStatus::kBadInput);
  EXPECT_EQ(r.plan(on_ground(), 0.0, NAN, tp, test::omav_model(), test::omav_bounds(), {}).status,
            PlanStatus::kBadInput);
  tp.climb_rate_m_s = 0.0;
  EXPECT_EQ(r.plan(on_ground(), 0.0, 1.0, tp, test::omav_model(), test::omav_bounds(), {}).status,
            PlanStatus::kBadInput);
}

TEST(TakeoffReference, AClimbBeyondTheBoundsIsInfeasible) {
  TakeoffParams tp;
  // 4.5 × (9.81 + 15) = 112 N > 0.8 × 90 N; the jerk, 30 · 5.77 / 3.75² = 12.3 m/s³
  // (smootherstep σ''max = 10/√3), needs only 55 N/s: the force is what is violated.
  tp.climb_rate_m_s = 30.0;
  tp.accel_m_s2 = 15.0;
  TakeoffReference r;
  const ReferencePlan p = r.plan(on_ground(), 0.0, 200.0, tp, test::omav_model(),
                                 test::omav_bounds(), {});
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_EQ(p.worst.kind, BoundKind::kForce);
  EXPECT_EQ(p.worst.axis, 2);
  EXPECT_NEAR(p.worst.value, 4.5 * (9.81 + 15.0), 0.5);  // the peak, within the sampling grid
  EXPECT_NEAR(p.worst.limit, 0.8 * 90.0, 1e-12);
}

HarmonicReferenceParams figure8() {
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

TEST(LandReference, FromHoverDescendsAtTheRateForeverWithoutAJump) {
  ReferencePoint hover;
  hover.p_W_m = Vec3(1.0, 2.0, 1.2);
  hover.q_WB = quat_from_euler_zyx(-0.5, 0.0, 0.0);
  LandParams lp;  // 0.3 m/s, 0.5 m/s²
  LandReference r;
  const double t0 = 10.0;
  ASSERT_TRUE(r.plan(hover, t0, lp, test::omav_model(), test::omav_bounds(), {}).ok());
  test::expect_same_point(r.evaluate(t0), hover, 1e-12, "start");
  EXPECT_EQ(r.descent_rate_m_s(), 0.3);
  double amax = 0.0;
  for (double t = t0; t < r.steady_s(); t += 1e-3) amax = std::max(amax, std::fabs(r.evaluate(t).a_W_m_s2.z()));
  EXPECT_LE(amax, lp.accel_m_s2 + 1e-9);
  // Steady descent: exactly the rate, below the start height and through the ground.
  for (double t : {r.steady_s(), r.steady_s() + 3.0, t0 + 30.0}) {
    const ReferencePoint p = r.evaluate(t);
    EXPECT_NEAR(p.v_W_m_s.z(), -0.3, 1e-12);
    EXPECT_NEAR(p.a_W_m_s2.norm() + p.j_W_m_s3.norm(), 0.0, 1e-12);
    EXPECT_NEAR((p.p_W_m.head<2>() - hover.p_W_m.head<2>()).norm(), 0.0, 1e-12);
  }
  // Distance: the ramp travels v·T_r/2, then v per second.
  const double Tr = 1.875 * 0.3 / 0.5;
  EXPECT_NEAR(r.evaluate(t0 + 30.0).p_W_m.z(), 1.2 - 0.3 * (30.0 - Tr / 2.0), 1e-9);
  EXPECT_LT(r.evaluate(t0 + 30.0).p_W_m.z(), 0.0);
  for (double t = t0 + 0.01; t < t0 + 4.0; t += 0.0731) test::expect_consistent(r, t);
}

TEST(LandReference, FromAMovingReferenceStartsWithoutAJumpAndInsideTheBounds) {
  const HarmonicReference fig8(figure8());
  const double t0 = 8.1;
  const ReferencePoint start = fig8.evaluate(t0);
  LandReference r;
  const ReferencePlan plan = r.plan(start, t0, LandParams{}, test::omav_model(),
                                    test::omav_bounds(), ReferencePlanParams{});
  ASSERT_TRUE(plan.ok());
  test::expect_same_point(r.evaluate(t0), start, 1e-9, "start");
  double largest = 0.0;
  for (double t = t0 + 0.01; t < r.steady_s() + 1.0; t += 0.0611)
    largest = std::max(largest, test::expect_consistent(r, t));
  EXPECT_GT(largest, 0.3);
  EXPECT_LT(test::independent_worst_ratio(r, t0, r.steady_s() + 1.0, 1e-3, test::omav_model(),
                                          test::omav_bounds(), 0.8),
            1.005);
  EXPECT_NEAR(r.evaluate(r.steady_s() + 1.0).v_W_m_s.z(), -0.3, 1e-12);
  EXPECT_NEAR(r.evaluate(r.steady_s() + 1.0).v_W_m_s.head<2>().norm(), 0.0, 1e-12);
}

TEST(FlightSegments, PlanAndEvaluateDoNotAllocate) {
  TakeoffReference to;
  LandReference la;
  double acc = 0.0;
  test::HeapGuard guard;
  const bool ok1 = to.plan(on_ground(), 0.0, 1.0, TakeoffParams{}, test::omav_model(),
                           test::omav_bounds(), {}).ok();
  const bool ok2 = la.plan(to.evaluate(5.0), 5.0, LandParams{}, test::omav_model(),
                           test::omav_bounds(), {}).ok();
  for (int k = 0; k < 300; ++k) acc += to.evaluate(0.02 * k).p_W_m.z() + la.evaluate(5.0 + 0.02 * k).p_W_m.z();
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(ok1 && ok2);
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
