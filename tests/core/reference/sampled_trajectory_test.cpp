// SampledTrajectory (core/reference/sampled_trajectory.hpp): the Reference contract checked
// against finite differences, interpolation and continuity at the knots, and the analytic
// figure eight (harmonic_reference.hpp) reproduced from its samples.
#include "core/reference/sampled_trajectory.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "core/reference/harmonic_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

// The project's standard figure eight (config/omav.yaml scenarios.figure8).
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

constexpr double kT = 30.0;  // the scenario's duration

std::vector<double> uniform_times(double T, double dt) {
  std::vector<double> t;
  const long n = std::lround(T / dt);
  for (long k = 0; k <= n; ++k) t.push_back(static_cast<double>(k) * dt);
  return t;
}

// Spacing drawn uniformly in [0.01, 0.1] s: the file format's maximum and down to 10x finer.
std::vector<double> irregular_times(double T, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> gap(0.01, 0.1);
  std::vector<double> t{0.0};
  while (t.back() < T) t.push_back(std::min(T, t.back() + gap(g)));
  return t;
}

std::vector<TrajectorySample> sample(const Reference& ref, const std::vector<double>& times) {
  std::vector<TrajectorySample> s;
  for (double t : times) {
    const ReferencePoint r = ref.evaluate(t);
    TrajectorySample x;
    x.t_s = t;
    x.p_W_m = r.p_W_m;
    x.q_WB = r.q_WB;
    x.v_W_m_s = r.v_W_m_s;
    x.w_B_rad_s = r.w_B_rad_s;
    x.a_W_m_s2 = r.a_W_m_s2;
    s.push_back(x);
  }
  return s;
}

std::unique_ptr<SampledTrajectory> build(const std::vector<TrajectorySample>& s, SampleColumns cols = {}) {
  auto tr = std::make_unique<SampledTrajectory>();
  const AssignResult r = tr->assign(s.data(), s.size(), cols);
  EXPECT_TRUE(r.ok()) << to_string(r.error) << " at " << r.index;
  return tr;
}

double angle_between(const Quat& a, const Quat& b) { return quat_log(a.conjugate() * b).norm(); }

// Times to check: uniformly random, and right at / just beside knots.
std::vector<double> check_times(const SampledTrajectory& tr, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(tr.start_s() + 1e-3, tr.end_s() - 1e-3);
  std::vector<double> t;
  for (int k = 0; k < 300; ++k) t.push_back(u(g));
  std::uniform_int_distribution<std::size_t> knot(1, tr.size() - 2);
  for (int k = 0; k < 100; ++k) {
    const double tk = tr.knot_time_s(knot(g));
    for (double d : {0.0, 1e-7, -1e-7, 2e-5, -2e-5}) t.push_back(tk + d);
  }
  return t;
}

// Max error over [0, 30] s (dt 1 ms) against the analytic figure eight, per quantity:
// p [m], v [m/s], a [m/s²], jerk [m/s³], q [rad], ω [rad/s], ω̇ [rad/s²], ω̈ [rad/s³]. The
// bounds are ~3-10x the measured errors (printed by the test; largest at the end of the
// phase ramp, t = 3 s, where the analytic jerk has a kink, and at the one-sided ends).
// For scale: the figure eight's |v| ≤ 0.7 m/s, |a| ≤ 0.9 m/s², |j| ≤ 1.3 m/s³, |ω| ≤ 0.4 rad/s.
struct Case {
  const char* name;
  std::vector<double> times;
  SampleColumns cols;
  double tol[8];
};

std::vector<Case> cases() {
  return {{"100 Hz, pose only", uniform_times(kT, 0.01), {}, {1e-9, 1e-6, 1e-4, 0.05, 1e-9, 1e-6, 1e-4, 0.05}},
          {"100 Hz, all columns", uniform_times(kT, 0.01), {true, true, true},
           {1e-10, 1e-8, 1e-5, 0.01, 1e-10, 1e-8, 1e-5, 0.005}},
          {"irregular <= 0.1 s, pose only", irregular_times(kT, 1), {}, {5e-6, 2e-4, 1e-2, 0.5, 2e-6, 1e-4, 5e-3, 0.5}},
          {"irregular <= 0.1 s, v and w", irregular_times(kT, 2), {true, true, false},
           {2e-7, 1e-5, 1e-3, 0.05, 2e-7, 1e-5, 5e-4, 0.05}},
          {"10 Hz, a only", uniform_times(kT, 0.1), {false, false, true}, {1e-5, 5e-4, 2e-2, 1.0, 5e-6, 5e-4, 1e-2, 1.0}}};
}

// Central differences, step kH: truncation h² f'''/6 (f''' ≲ 10² here → 1e-7) and rounding
// 1e-16/h ≈ 1e-12; straddling a knot, the next derivative jumps (C³, not C⁴), which leaves
// an O(h · jump) error in the highest one (jerk, ω̈): a looser bound there.
constexpr double kH = 1e-5;

TEST(SampledTrajectory, EveryDerivativeMatchesFiniteDifferencesIncludingAtKnots) {
  const HarmonicReference ref(figure8());
  for (const Case& c : cases()) {
    const auto tr = build(sample(ref, c.times), c.cols);
    double worst[6] = {0, 0, 0, 0, 0, 0};
    for (double t : check_times(*tr, 17)) {
      const ReferencePoint a = tr->evaluate(t - kH), b = tr->evaluate(t), d = tr->evaluate(t + kH);
      const double e[6] = {
          ((d.p_W_m - a.p_W_m) / (2 * kH) - b.v_W_m_s).norm(),
          ((d.v_W_m_s - a.v_W_m_s) / (2 * kH) - b.a_W_m_s2).norm(),
          ((d.a_W_m_s2 - a.a_W_m_s2) / (2 * kH) - b.j_W_m_s3).norm(),
          (quat_log(a.q_WB.conjugate() * d.q_WB) / (2 * kH) - b.w_B_rad_s).norm(),
          ((d.w_B_rad_s - a.w_B_rad_s) / (2 * kH) - b.wdot_B_rad_s2).norm(),
          ((d.wdot_B_rad_s2 - a.wdot_B_rad_s2) / (2 * kH) - b.wddot_B_rad_s3).norm()};
      for (int k = 0; k < 6; ++k) worst[k] = std::max(worst[k], e[k]);
    }
    std::printf("%-32s FD residual max: v %.1e a %.1e j %.1e | w %.1e wd %.1e wdd %.1e\n", c.name, worst[0],
                worst[1], worst[2], worst[3], worst[4], worst[5]);
    EXPECT_LT(worst[0], 1e-7) << c.name;
    EXPECT_LT(worst[1], 1e-6) << c.name;
    EXPECT_LT(worst[2], 1e-3) << c.name;
    EXPECT_LT(worst[3], 1e-7) << c.name;
    EXPECT_LT(worst[4], 1e-6) << c.name;
    EXPECT_LT(worst[5], 1e-3) << c.name;
  }
}

TEST(SampledTrajectory, ReproducesTheAnalyticFigureEight) {
  const HarmonicReference ref(figure8());
  for (const Case& c : cases()) {
    const auto tr = build(sample(ref, c.times), c.cols);
    double e[8] = {0, 0, 0, 0, 0, 0, 0, 0}, tmax[8] = {};
    for (double t = 0.0; t <= kT; t += 0.001) {
      const ReferencePoint r = ref.evaluate(t), s = tr->evaluate(t);
      const double x[8] = {(r.p_W_m - s.p_W_m).norm(),
                           (r.v_W_m_s - s.v_W_m_s).norm(),
                           (r.a_W_m_s2 - s.a_W_m_s2).norm(),
                           (r.j_W_m_s3 - s.j_W_m_s3).norm(),
                           angle_between(r.q_WB, s.q_WB),
                           (r.w_B_rad_s - s.w_B_rad_s).norm(),
                           (r.wdot_B_rad_s2 - s.wdot_B_rad_s2).norm(),
                           (r.wddot_B_rad_s3 - s.wddot_B_rad_s3).norm()};
      for (int k = 0; k < 8; ++k) {
        if (x[k] > e[k]) tmax[k] = t;
        e[k] = std::max(e[k], x[k]);
      }
    }
    std::printf("%-32s max error: p %.1e v %.1e a %.1e j %.1e | q %.1e w %.1e wd %.1e wdd %.1e\n", c.name, e[0],
                e[1], e[2], e[3], e[4], e[5], e[6], e[7]);
    const char* what[8] = {"p", "v", "a", "jerk", "q", "w", "wdot", "wddot"};
    for (int k = 0; k < 8; ++k) EXPECT_LT(e[k], c.tol[k]) << c.name << ": " << what[k] << " at t = " << tmax[k];
  }
}

TEST(SampledTrajectory, PassesThroughEveryPoint) {
  const HarmonicReference ref(figure8());
  for (const Case& c : cases()) {
    const auto pts = sample(ref, c.times);
    const auto tr = build(pts, c.cols);
    for (const TrajectorySample& x : pts) {
      const ReferencePoint r = tr->evaluate(x.t_s);
      ASSERT_LT((r.p_W_m - x.p_W_m).norm(), 1e-12) << c.name << " t=" << x.t_s;
      ASSERT_LT(angle_between(r.q_WB, x.q_WB), 1e-12) << c.name << " t=" << x.t_s;
      if (c.cols.velocity) {
        ASSERT_LT((r.v_W_m_s - x.v_W_m_s).norm(), 1e-12) << c.name;
      }
      if (c.cols.body_rate) {
        ASSERT_LT((r.w_B_rad_s - x.w_B_rad_s).norm(), 1e-12) << c.name;
      }
      if (c.cols.acceleration) {
        ASSERT_LT((r.a_W_m_s2 - x.a_W_m_s2).norm(), 1e-10) << c.name;
      }
    }
  }
}

// Left and right limits at every knot agree in p, v, a, jerk, q, ω, ω̇, ω̈ (C³). ε = 1e-9 s:
// a C³ curve moves by ≲ ε · (next derivative) between the two evaluations, a jump of any of
// these would show as ≥ its size.
TEST(SampledTrajectory, IsContinuousAcrossKnotsUpToJerkAndAngularJerk) {
  const HarmonicReference ref(figure8());
  constexpr double eps = 1e-9;
  for (const Case& c : cases()) {
    const auto tr = build(sample(ref, c.times), c.cols);
    double worst = 0.0;
    for (std::size_t i = 1; i + 1 < tr->size(); ++i) {
      const double t = tr->knot_time_s(i);
      const ReferencePoint a = tr->evaluate(t - eps), b = tr->evaluate(t + eps);
      // scale each by 1 / (the largest value the figure eight gives it) so one bound fits all
      const double d[8] = {(a.p_W_m - b.p_W_m).norm(), (a.v_W_m_s - b.v_W_m_s).norm(),
                           (a.a_W_m_s2 - b.a_W_m_s2).norm(), (a.j_W_m_s3 - b.j_W_m_s3).norm(),
                           std::min((a.q_WB.coeffs() - b.q_WB.coeffs()).norm(), 2.0),
                           (a.w_B_rad_s - b.w_B_rad_s).norm(), (a.wdot_B_rad_s2 - b.wdot_B_rad_s2).norm(),
                           (a.wddot_B_rad_s3 - b.wddot_B_rad_s3).norm()};
      for (double x : d) worst = std::max(worst, x);
    }
    EXPECT_LT(worst, 1e-6) << c.name;
  }
}

// A quartic position and a uniform rotation are inside what the stencil differentiates exactly
// and the septic Hermite spans, so they are reproduced to rounding, whatever the spacing.
TEST(SampledTrajectory, ReproducesAQuarticAndAUniformRotationExactly) {
  const Vec3 c1(0.3, -0.2, 0.1), c2(0.05, 0.02, -0.03), c3(-0.01, 0.004, 0.002), c4(0.001, -0.0005, 0.0002);
  const Vec3 w(0.4, -0.7, 1.1);  // rad/s, constant in the body
  const Quat q0 = quat_from_euler_zyx(0.5, -0.2, 0.3);
  auto p = [&](double t) -> Vec3 { return Vec3(1, 2, 3) + c1 * t + c2 * t * t + c3 * t * t * t + c4 * t * t * t * t; };
  auto v = [&](double t) -> Vec3 { return c1 + 2 * c2 * t + 3 * c3 * t * t + 4 * c4 * t * t * t; };
  auto a = [&](double t) -> Vec3 { return 2 * c2 + 6 * c3 * t + 12 * c4 * t * t; };
  auto j = [&](double t) -> Vec3 { return 6 * c3 + 24 * c4 * t; };
  std::vector<TrajectorySample> pts;
  for (double t : irregular_times(10.0, 9)) {
    TrajectorySample x;
    x.t_s = t;
    x.p_W_m = p(t);
    x.q_WB = q0 * quat_exp(w * t);
    pts.push_back(x);
  }
  const auto tr = build(pts);
  for (double t = 0.0; t <= 10.0; t += 0.0037) {
    const ReferencePoint r = tr->evaluate(t);
    ASSERT_LT((r.p_W_m - p(t)).norm(), 1e-10) << t;
    ASSERT_LT((r.v_W_m_s - v(t)).norm(), 1e-9) << t;
    ASSERT_LT((r.a_W_m_s2 - a(t)).norm(), 1e-7) << t;
    ASSERT_LT((r.j_W_m_s3 - j(t)).norm(), 1e-5) << t;
    ASSERT_LT(angle_between(r.q_WB, q0 * quat_exp(w * t)), 1e-10) << t;
    ASSERT_LT((r.w_B_rad_s - w).norm(), 1e-9) << t;
    ASSERT_LT(r.wdot_B_rad_s2.norm(), 1e-7) << t;
    ASSERT_LT(r.wddot_B_rad_s3.norm(), 1e-5) << t;
  }
}

// Given v, ω, a columns are the curve's values at the knots, even where they disagree with
// the pose samples (here: twice the true v and ω); between knots the curve stays consistent.
TEST(SampledTrajectory, UsesTheGivenVelocityRateAndAccelerationColumns) {
  const HarmonicReference ref(figure8());
  auto pts = sample(ref, uniform_times(kT, 0.05));
  for (auto& x : pts) {
    x.v_W_m_s *= 2.0;
    x.w_B_rad_s *= 2.0;
    x.a_W_m_s2 = Vec3(0.1, -0.2, 0.3);
  }
  const auto tr = build(pts, {true, true, true});
  const auto plain = build(pts, {});
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const ReferencePoint r = tr->evaluate(pts[i].t_s), q = plain->evaluate(pts[i].t_s);
    ASSERT_LT((r.v_W_m_s - pts[i].v_W_m_s).norm(), 1e-12) << i;
    ASSERT_LT((r.w_B_rad_s - pts[i].w_B_rad_s).norm(), 1e-12) << i;
    ASSERT_LT((r.a_W_m_s2 - pts[i].a_W_m_s2).norm(), 1e-10) << i;
    if (pts[i].v_W_m_s.norm() > 0.1) {  // the pose-only curve ignores them: half the given v
      EXPECT_LT((q.v_W_m_s - 0.5 * pts[i].v_W_m_s).norm(), 1e-3 * pts[i].v_W_m_s.norm()) << i;
    }
  }
}

TEST(SampledTrajectory, HoldsTheFirstAndLastPoseAtRestOutsideItsTimeRange) {
  const HarmonicReference ref(figure8());
  auto pts = sample(ref, uniform_times(kT, 0.01));
  for (auto& x : pts) x.t_s += 2.0;  // [2, 32] s: a start time other than 0 is allowed here
  const auto tr = build(pts);
  EXPECT_DOUBLE_EQ(tr->start_s(), 2.0);
  EXPECT_DOUBLE_EQ(tr->end_s(), 32.0);
  const ReferencePoint end_in = tr->evaluate(32.0);
  EXPECT_GT(end_in.v_W_m_s.norm(), 0.1);  // the figure eight is still moving at its end
  for (double t : {32.0 + 1e-9, 33.0, 1e9, std::numeric_limits<double>::infinity()}) {
    const ReferencePoint r = tr->evaluate(t);
    EXPECT_LT((r.p_W_m - pts.back().p_W_m).norm(), 1e-15) << t;
    EXPECT_LT(angle_between(r.q_WB, pts.back().q_WB), 1e-12) << t;
    EXPECT_EQ(r.v_W_m_s.norm() + r.a_W_m_s2.norm() + r.j_W_m_s3.norm() + r.w_B_rad_s.norm() +
                  r.wdot_B_rad_s2.norm() + r.wddot_B_rad_s3.norm(),
              0.0)
        << t;
  }
  for (double t : {2.0 - 1e-9, 0.0, -5.0, std::numeric_limits<double>::quiet_NaN()}) {
    const ReferencePoint r = tr->evaluate(t);
    EXPECT_LT((r.p_W_m - pts.front().p_W_m).norm(), 1e-15) << t;
    EXPECT_LT(angle_between(r.q_WB, pts.front().q_WB), 1e-12) << t;
    EXPECT_EQ(r.v_W_m_s.norm() + r.w_B_rad_s.norm() + r.a_W_m_s2.norm() + r.wdot_B_rad_s2.norm(), 0.0) << t;
  }
}

TEST(SampledTrajectory, QuaternionSignFlipsBetweenRowsChangeNothing) {
  const HarmonicReference ref(figure8());
  const auto pts = sample(ref, irregular_times(kT, 4));
  auto flipped = pts;
  std::mt19937 g(8);
  for (auto& x : flipped)
    if (g() % 2) x.q_WB.coeffs() = -x.q_WB.coeffs();
  const auto a = build(pts), b = build(flipped);
  Quat prev = b->evaluate(0.0).q_WB;
  for (double t = 0.0; t <= kT; t += 0.0013) {
    const ReferencePoint ra = a->evaluate(t), rb = b->evaluate(t);
    ASSERT_LT(angle_between(ra.q_WB, rb.q_WB), 1e-12) << t;
    ASSERT_LT((ra.w_B_rad_s - rb.w_B_rad_s).norm(), 1e-9) << t;
    ASSERT_LT((ra.wddot_B_rad_s3 - rb.wddot_B_rad_s3).norm(), 1e-6) << t;
    ASSERT_LT((rb.q_WB.coeffs() - prev.coeffs()).norm(), 0.01) << "the returned q is continuous, t=" << t;
    prev = rb.q_WB;
  }
}

TEST(SampledTrajectory, NormalisesQuaternionsWithinTheTolerance) {
  const HarmonicReference ref(figure8());
  auto pts = sample(ref, uniform_times(5.0, 0.02));
  const auto exact = build(pts);
  for (std::size_t i = 0; i < pts.size(); ++i)
    pts[i].q_WB.coeffs() *= 1.0 + (i % 2 ? 0.9 : -0.9) * SampledTrajectory::kQuatNormTolerance;
  const auto scaled = build(pts);
  for (double t = 0.0; t <= 5.0; t += 0.01) {
    EXPECT_NEAR(scaled->evaluate(t).q_WB.norm(), 1.0, 1e-12);
    EXPECT_LT(angle_between(scaled->evaluate(t).q_WB, exact->evaluate(t).q_WB), 1e-12) << t;
  }
}

TEST(SampledTrajectory, RefusesBadPointsAndNamesTheFirstOne) {
  const HarmonicReference ref(figure8());
  const auto good = sample(ref, uniform_times(2.0, 0.01));
  SampledTrajectory& tr = *std::make_unique<SampledTrajectory>().release();
  std::unique_ptr<SampledTrajectory> owner(&tr);
  ASSERT_TRUE(tr.assign(good.data(), good.size(), {}).ok());
  ASSERT_TRUE(tr.valid());
  auto expect = [&](std::vector<TrajectorySample> s, SampleColumns cols, SampleError e, std::size_t index) {
    const AssignResult r = tr.assign(s.data(), s.size(), cols);
    EXPECT_EQ(r.error, e) << to_string(r.error);
    EXPECT_EQ(r.index, index);
    EXPECT_FALSE(tr.valid()) << "a failed assign leaves no points";
    const ReferencePoint p = tr.evaluate(0.5);
    EXPECT_EQ(p.p_W_m.norm() + p.v_W_m_s.norm(), 0.0);
  };
  expect({good.begin(), good.begin() + 4}, {}, SampleError::kTooFewPoints, 4);
  std::vector<TrajectorySample> many(SampledTrajectory::kCapacity + 1);
  for (std::size_t i = 0; i < many.size(); ++i) many[i].t_s = 0.01 * static_cast<double>(i);
  expect(many, {}, SampleError::kTooManyPoints, SampledTrajectory::kCapacity + 1);
  many.pop_back();
  EXPECT_TRUE(tr.assign(many.data(), many.size(), {}).ok()) << "exactly the capacity fits";
  auto bad = good;
  bad[7].p_W_m.y() = std::numeric_limits<double>::quiet_NaN();
  expect(bad, {}, SampleError::kNonFinite, 7);
  bad = good;
  bad[9].v_W_m_s.x() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(tr.assign(bad.data(), bad.size(), {}).ok()) << "a column not given is not read";
  expect(bad, {true, false, false}, SampleError::kNonFinite, 9);
  bad = good;
  bad[12].t_s = bad[11].t_s;
  expect(bad, {}, SampleError::kTimeNotIncreasing, 12);
  bad = good;
  bad[20].q_WB.coeffs() *= 1.0 + 1.1 * SampledTrajectory::kQuatNormTolerance;
  expect(bad, {}, SampleError::kQuaternionNotUnit, 20);
  bad = good;
  for (std::size_t i = 30; i < bad.size(); ++i) bad[i].q_WB = bad[i].q_WB * quat_exp(Vec3(0, 0, 0.7));  // 40°
  expect(bad, {}, SampleError::kRotationStepTooLarge, 30);
}

TEST(SampledTrajectory, AssignAndEvaluateDoNotAllocate) {
  const HarmonicReference ref(figure8());
  const auto pts = sample(ref, uniform_times(kT, 0.01));
  auto tr = std::make_unique<SampledTrajectory>();
  double acc = 0.0;
  {
    test::HeapGuard guard;
    const AssignResult r = tr->assign(pts.data(), pts.size(), {true, true, true});
    for (int k = -10; k < 4000; ++k) acc += tr->evaluate(0.0077 * k).wddot_B_rad_s3.x();
    EXPECT_EQ(guard.count(), 0u);
    EXPECT_TRUE(r.ok());
  }
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace omav
