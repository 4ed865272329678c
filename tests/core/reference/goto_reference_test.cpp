#include "core/reference/goto_reference.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/harmonic_reference.hpp"
#include "tests/support/reference_checks.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

using test::omav_bounds;
using test::omav_model;

constexpr double kPi = 3.14159265358979323846;

ReferencePoint hover_at(const Vec3& p) {
  ReferencePoint r;
  r.p_W_m = p;
  return r;
}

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

// The case: from hover to a pose 2 m and 90° of yaw away.
const Vec3 kStart_W_m(0.0, 0.0, 1.0);
const Vec3 kTarget_W_m(2.0, 0.0, 1.0);
const Quat kTargetYaw90 = quat_from_euler_zyx(kPi / 2.0, 0.0, 0.0);

TEST(GotoReference, FromHoverStaysInsideEveryNmpcBoundAndIsMinimal) {
  GotoReference g;
  const ReferencePlanParams pp;  // margin 0.8
  const double t0 = 3.0;
  const ReferencePlan plan =
      g.plan(hover_at(kStart_W_m), t0, kTarget_W_m, kTargetYaw90, omav_model(), omav_bounds(), pp);
  ASSERT_EQ(plan.status, PlanStatus::kOk) << plan_status_name(plan.status);
  std::printf("2 m / 90 deg go-to from hover: duration %.4f s, worst %s[%d] %.3f of the 0.8 bound, "
              "%d evaluations\n",
              plan.duration_s, bound_kind_name(plan.worst.kind), plan.worst.axis,
              plan.worst.ratio, plan.evaluations);
  EXPECT_LE(plan.evaluations, kPlanMaxEvaluations);
  EXPECT_NEAR(g.end_s() - g.start_s(), plan.duration_s, 1e-12);

  // Every wrench and wrench rate on a 1 ms grid over the whole go-to (and after it) is inside
  // the NMPC bounds, and inside the 0.8 margin up to the planner's 129-sample grid (0.5 %);
  // computed independently of core's wrench_demand/bound_use.
  const double t1 = g.end_s() + 1.0;
  const double full = test::independent_worst_ratio(g, t0, t1, 1e-3, omav_model(), omav_bounds());
  EXPECT_LT(full, 1.0);
  const double margin =
      test::independent_worst_ratio(g, t0, t1, 1e-3, omav_model(), omav_bounds(), 0.8);
  EXPECT_LT(margin, 1.005);
  // The bound is actually reached (the plan is not slack): within 1 % of the margin.
  EXPECT_GT(margin, 0.99);
  // core's own scan agrees.
  const BoundUse core_scan =
      test::fine_scan(g, t0, t1, 1e-3, omav_model(), omav_bounds().scaled(0.8));
  EXPECT_NEAR(core_scan.ratio, margin, 1e-3) << bound_kind_name(core_scan.kind);

  // Minimal: 5 % shorter leaves the margin (checked on the same fine grid).
  GotoReference shorter;
  shorter.set(hover_at(kStart_W_m), t0, kTarget_W_m, kTargetYaw90, 0.95 * plan.duration_s);
  EXPECT_GT(test::independent_worst_ratio(shorter, t0, shorter.end_s(), 1e-3, omav_model(),
                                          omav_bounds(), 0.8),
            1.0)
      << "a 5 % shorter go-to still fits: the plan is not minimal";

  // Ends at rest at the target, attitude exact.
  const ReferencePoint end = g.evaluate(g.end_s());
  ReferencePoint want = hover_at(kTarget_W_m);
  want.q_WB = kTargetYaw90;
  test::expect_same_point(end, want, 1e-12, "end");
  test::expect_same_point(g.evaluate(g.end_s() + 5.0), want, 1e-12, "after the end");
  // Starts at the start, derivatives included.
  test::expect_same_point(g.evaluate(t0), hover_at(kStart_W_m), 1e-12, "start");
}

TEST(GotoReference, EveryDerivativeMatchesFiniteDifferences) {
  GotoReference g;
  g.set(hover_at(kStart_W_m), 0.0, kTarget_W_m, kTargetYaw90, 2.0);
  double largest = 0.0;
  for (double t = 0.05; t < 2.0; t += 0.137) largest = std::max(largest, test::expect_consistent(g, t));
  EXPECT_GT(largest, 1.0);  // the check saw real motion
}

TEST(GotoReference, FromAMovingStartMatchesItAndStaysInsideTheBounds) {
  const HarmonicReference fig8(figure8());
  const double t0 = 6.3;  // mid figure eight: moving, accelerating, rotating on all axes
  const ReferencePoint start = fig8.evaluate(t0);
  ASSERT_GT(start.v_W_m_s.norm(), 0.3);
  ASSERT_GT(start.w_B_rad_s.norm(), 0.1);
  const Vec3 target(-1.0, 1.5, 2.0);
  const Quat q_T = quat_from_euler_zyx(-2.0, 0.3, -0.2);
  GotoReference g;
  const ReferencePlan plan =
      g.plan(start, t0, target, q_T, omav_model(), omav_bounds(), ReferencePlanParams{});
  ASSERT_EQ(plan.status, PlanStatus::kOk)
      << bound_kind_name(plan.worst.kind) << "[" << plan.worst.axis << "] " << plan.worst.value
      << " vs " << plan.worst.limit << " at " << plan.worst.t_s;
  std::printf("moving start: duration %.4f s\n", plan.duration_s);
  test::expect_same_point(g.evaluate(t0), start, 1e-9, "start");
  // Right after the switch the sample is still the figure eight's: no jump in any field
  // (differences are O(1e-7 s × the next derivative, ≤ ~1e3 here)).
  test::expect_same_point(g.evaluate(t0 + 1e-7), fig8.evaluate(t0 + 1e-7), 1e-3, "t0+");
  ReferencePoint want = hover_at(target);
  want.q_WB = q_T;
  test::expect_same_point(g.evaluate(g.end_s()), want, 1e-9, "end");
  // ... and arrives there continuously (the left limit; the polynomial is cut off at T).
  test::expect_same_point(g.evaluate(g.end_s() - 1e-9), want, 1e-6, "end-");
  double largest = 0.0;
  for (double t = t0 + 0.01; t < g.end_s(); t += 0.0931) largest = std::max(largest, test::expect_consistent(g, t));
  EXPECT_GT(largest, 0.5);
  EXPECT_LT(test::independent_worst_ratio(g, t0, g.end_s(), 1e-3, omav_model(), omav_bounds(), 0.8),
            1.005);
}

TEST(GotoReference, LargeRotationsFromARotatingStartAreConsistent) {
  // A start spinning about an oblique axis to a target rotated ~170°: the attitude correction
  // goes through large angles where the chart's Jacobian is far from identity.
  ReferencePoint start = hover_at(Vec3(0, 0, 1));
  start.q_WB = quat_from_euler_zyx(0.4, -0.3, 0.2);
  start.v_W_m_s = Vec3(0.5, -0.2, 0.1);
  start.a_W_m_s2 = Vec3(0.3, 0.4, -0.2);
  start.j_W_m_s3 = Vec3(-1.0, 0.5, 0.7);
  start.w_B_rad_s = Vec3(0.8, -0.5, 1.2);
  start.wdot_B_rad_s2 = Vec3(-2.0, 1.0, 0.5);
  start.wddot_B_rad_s3 = Vec3(5.0, -3.0, 2.0);
  const Quat q_T = start.q_WB * Quat(Eigen::AngleAxisd(2.97, Vec3(1, 2, -1).normalized()));
  GotoReference g;
  g.set(start, 1.0, Vec3(1, 1, 1), q_T, 3.0);
  test::expect_same_point(g.evaluate(1.0), start, 1e-9, "start");
  for (double t = 1.01; t < 4.0; t += 0.173) test::expect_consistent(g, t);
  EXPECT_LT(g.evaluate(4.0).q_WB.angularDistance(q_T), 1e-12);
  ReferencePoint want = hover_at(Vec3(1, 1, 1));
  want.q_WB = q_T;
  test::expect_same_point(g.evaluate(4.0 - 1e-9), want, 1e-6, "end-");
}

// Each kind of bound limits some go-to from hover: the plan is inside all of them on a fine
// grid (independent computation) and a 5 % shorter go-to is not, and the binding bound and
// the duration are the ones the septic profile predicts for a single-axis rest-to-rest step
// D (peak 2nd derivative 7.5132 D/T², peak 3rd 52.5 D/T³; limits 0.8 × bound / mass or
// inertia; T = the larger of the two solutions).
struct GotoCase {
  const char* what;
  Vec3 dp_W_m;
  Vec3 euler_rad;  // yaw, pitch, roll
  BoundKind binding;
  double T_s;  // hand-derived
};
void PrintTo(const GotoCase& c, std::ostream* os) { *os << c.what; }  // not the padding bytes

class GotoBinding : public ::testing::TestWithParam<GotoCase> {};

TEST_P(GotoBinding, IsMinimalAndLimitedByTheExpectedBound) {
  const GotoCase& c = GetParam();
  const Vec3 p0(0.3, -0.2, 1.0);
  const Vec3 target = p0 + c.dp_W_m;
  const Quat q_T = quat_from_euler_zyx(c.euler_rad(0), c.euler_rad(1), c.euler_rad(2));
  GotoReference g;
  const ReferencePlan plan =
      g.plan(hover_at(p0), 0.0, target, q_T, omav_model(), omav_bounds(), ReferencePlanParams{});
  ASSERT_TRUE(plan.ok());
  std::printf("%s: %.4f s, bound %s[%d]\n", c.what, plan.duration_s,
              bound_kind_name(plan.worst.kind), plan.worst.axis);
  EXPECT_EQ(plan.worst.kind, c.binding) << bound_kind_name(plan.worst.kind);
  EXPECT_NEAR(plan.duration_s, c.T_s, 0.003 * c.T_s);
  const double m = test::independent_worst_ratio(g, 0.0, g.end_s(), 5e-4, omav_model(),
                                                 omav_bounds(), 0.8);
  EXPECT_LT(m, 1.005);
  EXPECT_GT(m, 0.99);
  GotoReference shorter;
  shorter.set(hover_at(p0), 0.0, target, q_T, 0.95 * plan.duration_s);
  EXPECT_GT(test::independent_worst_ratio(shorter, 0.0, shorter.end_s(), 5e-4, omav_model(),
                                          omav_bounds(), 0.8),
            1.0);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, GotoBinding,
    ::testing::Values(
        // 2 m: a 32/4.5 m/s² → T = 1.4536 s; jerk 160/4.5 m/s³ → T = 1.4347 s.
        GotoCase{"2 m along x", Vec3(2, 0, 0), Vec3::Zero(), BoundKind::kForce, 1.4536},
        // 0.1 m: force → T = 0.3250 s, jerk → T = 0.5285 s: the force rate binds.
        GotoCase{"0.1 m along y", Vec3(0, 0.1, 0), Vec3::Zero(), BoundKind::kForceRate, 0.5285},
        // 0.1 rad yaw: ω̇ 3.2/0.18 → T = 0.2056 s, ω̈ 32/0.18 → T = 0.3091 s.
        GotoCase{"0.1 rad yaw", Vec3::Zero(), Vec3(0.1, 0, 0), BoundKind::kTorqueRate, 0.3091},
        // 3 rad yaw: ω̇ → T = 1.1260 s, ω̈ → T = 0.9604 s: the torque binds.
        GotoCase{"3 rad yaw", Vec3::Zero(), Vec3(3.0, 0, 0), BoundKind::kTorque, 1.1260}));

TEST(GotoReference, OutOfReachWithinTheMaximumDurationIsReportedInfeasible) {
  ReferencePlanParams pp;
  pp.max_duration_s = 0.8;  // 2 m in 0.8 s needs ~2.5 g laterally
  GotoReference g;
  g.set(hover_at(kStart_W_m), 0.0, kStart_W_m, Quat::Identity(), 1.0);  // the reference in use
  const ReferencePlan plan =
      g.plan(hover_at(kStart_W_m), 0.0, kTarget_W_m, kTargetYaw90, omav_model(), omav_bounds(), pp);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_GT(plan.worst.ratio, 1.0);
  EXPECT_NE(plan.worst.kind, BoundKind::kNone);
  EXPECT_GT(std::fabs(plan.worst.value), std::fabs(plan.worst.limit));
  // Tried 0.2, 0.4 and 0.8 s (the doubling clamped to the maximum), one scan of
  // kPlanSamples + 1 each.
  EXPECT_EQ(plan.evaluations, 3 * (kPlanSamples + 1));
  // The reference in use is untouched.
  EXPECT_NEAR((g.evaluate(0.5).p_W_m - kStart_W_m).norm(), 0.0, 1e-15);
}

TEST(GotoReference, AStartBeyondTheBoundsIsInfeasibleAtAnyDuration) {
  ReferencePoint start = hover_at(kStart_W_m);
  start.a_W_m_s2 = Vec3(9.0, 0.0, 0.0);  // 40.5 N laterally > 0.8 × 40 N
  GotoReference g;
  const ReferencePlan plan = g.plan(start, 0.0, kTarget_W_m, Quat::Identity(), omav_model(),
                                    omav_bounds(), ReferencePlanParams{});
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_EQ(plan.worst.kind, BoundKind::kForce);
  EXPECT_EQ(plan.worst.axis, 0);
  EXPECT_NEAR(plan.worst.t_s, 0.0, 1e-12);
}

TEST(GotoReference, BadInputIsRefused) {
  GotoReference g;
  const auto P = omav_model();
  const auto B = omav_bounds();
  EXPECT_EQ(g.plan(hover_at(kStart_W_m), 0.0, Vec3(NAN, 0, 0), Quat::Identity(), P, B, {}).status,
            PlanStatus::kBadInput);
  EXPECT_EQ(g.plan(hover_at(kStart_W_m), 0.0, kTarget_W_m, Quat(2, 0, 0, 0), P, B, {}).status,
            PlanStatus::kBadInput);
  ReferencePlanParams pp;
  pp.margin = 1.5;
  EXPECT_EQ(g.plan(hover_at(kStart_W_m), 0.0, kTarget_W_m, Quat::Identity(), P, B, pp).status,
            PlanStatus::kBadInput);
  pp = ReferencePlanParams{};
  pp.max_duration_s = 1e9;  // more doublings than the compute bound allows
  EXPECT_EQ(g.plan(hover_at(kStart_W_m), 0.0, kTarget_W_m, Quat::Identity(), P, B, pp).status,
            PlanStatus::kBadInput);
}

TEST(GotoReference, NmpcParamsConvertToTheSameBounds) {
  nmpc::NmpcParams n;
  n.f_max_B_N = Vec3(40, 40, 90);
  n.f_min_B_N = -n.f_max_B_N;
  n.tau_max_B_Nm = Vec3(6, 6, 4);
  const WrenchBounds b = nmpc::reference_bounds(n);
  const WrenchBounds e = omav_bounds();
  EXPECT_EQ(b.f_max_B_N, e.f_max_B_N);
  EXPECT_EQ(b.f_min_B_N, e.f_min_B_N);
  EXPECT_EQ(b.tau_max_B_Nm, e.tau_max_B_Nm);
  EXPECT_EQ(b.fdot_max_B_N_s, e.fdot_max_B_N_s);
  EXPECT_EQ(b.taudot_max_B_Nm_s, e.taudot_max_B_Nm_s);
}

TEST(GotoReference, PlanAndEvaluateDoNotAllocate) {
  const HarmonicReference fig8(figure8());
  const ReferencePoint start = fig8.evaluate(6.3);
  GotoReference g;
  const RigidBodyParams P = omav_model();
  const WrenchBounds B = omav_bounds();
  const ReferencePlanParams pp;
  double acc = 0.0;
  test::HeapGuard guard;
  const ReferencePlan plan = g.plan(start, 6.3, kTarget_W_m, kTargetYaw90, P, B, pp);
  for (int k = 0; k < 300; ++k) acc += g.evaluate(6.3 + 0.01 * k).p_W_m.x();
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(plan.ok());
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
