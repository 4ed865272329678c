// Issue 16, item 3: the actuator-lag observer against today's (rigid_body) on a disturbance
// step, both flown in the same test with nmpc-ekf in omav_sim's lock-step loop.
//
// Settling time (docs/steep-attitude.md; the definition of tools/ekf_sweep): a world-force
// step of F = 3 N along y at t_s = 3 s while hovering, flown with seeds 1..4 (sensor noise);
// per run e(t) = Δf̂_y(t) − (Δf̂_y,pre + F), Δf̂_y,pre the mean estimate over the 0.5 s before
// the step (it already holds the constant disturbance and the model mismatch); settling time
// = the last time after the step at which the SEED-AVERAGED |e| is ≥ 10 % of F, minus t_s
// (the response of the mean, apart from the estimate's noise, which is measured separately:
// the standard deviation of Δf̂_y over the 0.5 s before the step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/omav_sim/sim_runner.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
constexpr double kStepTime_s = 3.0;
constexpr double kStep_N = 3.0;

constexpr int kSeeds = 4;

struct StepResult {
  double settle_s{NAN};
  double noise_N{0.0};                // pre-step std of Δf̂_y, mean over the seeds
  double peak_position_error_m{0.0};  // |p − p_ref| after the step, worst seed
  std::uint64_t twist_over_gate{0};   // summed over the seeds
  double twist_nis_max{0.0};
};

StepResult fly_steps(const std::string& observer, const std::string& extra_override = "") {
  StepResult r;
  std::vector<double> t, e_sum;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    config::YamlNode root = config::YamlNode::load_file(kConfig);
    root.set_override("ekf.observer=" + observer);
    if (!extra_override.empty()) root.set_override(extra_override);
    root.set_override("sim.disturbance.step_time_s=3.0");
    root.set_override("sim.disturbance.step_force_W_N=[0.0,3.0,0.0]");
    SimOptions o;
    o.scenario = "hover";
    o.controller = "nmpc-ekf";
    o.duration_s = 6.0;
    o.seed = static_cast<std::uint64_t>(seed);
    const SimRun run = run_simulation(root, o);
    const auto& log = run.log.samples();
    double pre = 0.0, pre2 = 0.0;
    int n_pre = 0;
    for (const auto& s : log)
      if (s.t_s >= kStepTime_s - 0.5 && s.t_s < kStepTime_s) {
        pre += s.disturbance_hat(1);
        pre2 += s.disturbance_hat(1) * s.disturbance_hat(1);
        ++n_pre;
      }
    EXPECT_GT(n_pre, 90) << observer;
    pre /= n_pre;
    r.noise_N += std::sqrt(std::max(0.0, pre2 / n_pre - pre * pre)) / kSeeds;
    if (seed == 1) {
      t.resize(log.size());
      e_sum.assign(log.size(), 0.0);
    }
    EXPECT_EQ(log.size(), t.size());  // lock-step: the same sample times every seed
    for (std::size_t i = 0; i < log.size() && i < t.size(); ++i) {
      const auto& s = log[i];
      t[i] = s.t_s;
      e_sum[i] += s.disturbance_hat(1) - (pre + kStep_N);
      if (s.t_s < kStepTime_s) continue;
      // The plant really stepped (the truth column: −0.5 N constant + the step), so the
      // test measures the observer.
      EXPECT_NEAR(s.disturbance_true(1) - (-0.5), kStep_N, 0.01) << s.t_s;
      r.peak_position_error_m = std::max(r.peak_position_error_m, (s.p_W_m - s.p_ref_W_m).norm());
    }
    r.twist_over_gate += run.status.alloc.observer.twist_over_gate;
    r.twist_nis_max = std::max(r.twist_nis_max, run.status.alloc.observer.twist_nis_max);
  }
  double last_out = kStepTime_s;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= kStepTime_s && std::abs(e_sum[i] / kSeeds) >= 0.1 * kStep_N) last_out = t[i];
  // Settled if the mean stayed in the band for the last second of the run.
  if (!t.empty() && last_out < t.back() - 1.0) r.settle_s = last_out - kStepTime_s;
  return r;
}

void print(const char* name, const StepResult& r) {
  std::printf("%-28s settling %.3f s, pre-step noise %.3f N, peak position error %.4f m, "
              "twist NIS over the gate %llu (max %.1f)\n",
              name, r.settle_s, r.noise_N, r.peak_position_error_m,
              static_cast<unsigned long long>(r.twist_over_gate), r.twist_nis_max);
}

TEST(ObserverStep, ActuatorLagObserverSettlesAtLeastTwiceAsFastAsTheRigidBodyOne) {
  const StepResult rb = fly_steps("rigid_body");
  const StepResult lag = fly_steps("actuator_lag");
  print("rigid_body (shipped)", rb);
  print("actuator_lag (shipped)", lag);
  ASSERT_TRUE(std::isfinite(rb.settle_s));
  ASSERT_TRUE(std::isfinite(lag.settle_s));
  EXPECT_LE(2.0 * lag.settle_s, rb.settle_s);
  // The faster estimate is used by the NMPC: the vehicle is pushed off less.
  EXPECT_LT(lag.peak_position_error_m, rb.peak_position_error_m);
  // The twist gate stays meaningful: with the actuator model no more twist innovations
  // exceed it than without.
  EXPECT_LE(lag.twist_over_gate, rb.twist_over_gate);
}

TEST(ObserverStep, TheActuatorModelItselfMakesTheFilterFasterAtTheSameKnob) {
  // The rigid-body filter with the actuator-lag observer's faster knob: the speed-up is not
  // only the knob. (Mutation: with the lag removed from the process model the two are equal.)
  const StepResult rb_fast = fly_steps("rigid_body", "ekf.disturbance_time_constant_s=0.1");
  const StepResult lag = fly_steps("actuator_lag");
  print("rigid_body, knob 0.1 s", rb_fast);
  print("actuator_lag (shipped)", lag);
  ASSERT_TRUE(std::isfinite(rb_fast.settle_s));
  ASSERT_TRUE(std::isfinite(lag.settle_s));
  EXPECT_LE(1.5 * lag.settle_s, rb_fast.settle_s);
}

TEST(ObserverStep, ActuatorLagObserverFliesTheFlipWithoutTouchingTheHeap) {
  // The flip (360° about body x in 12 s, docs/steep-attitude.md: with the widened force box)
  // with the actuator-lag observer: the loop (observer predict/update included) stays
  // heap-free, and the turn is tracked (bounds well above the measured 5 mm / 0.21°).
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  root.set_override("ekf.observer=actuator_lag");
  root.set_override("vehicle.wrench_limits.force_N=[60.0,60.0,90.0]");
  SimOptions o;
  o.scenario = "flip";
  o.controller = "nmpc-ekf";
  struct Ctx {
    std::size_t start{0}, count{0};
  } ctx;
  auto hook = [](bool begin, void* p) {
    auto* c = static_cast<Ctx*>(p);
    if (begin) c->start = test::heap_allocations();
    else c->count = test::heap_allocations() - c->start;
  };
  const SimRun run = run_simulation(root, o, hook, &ctx);
  EXPECT_EQ(ctx.count, 0u);
  for (int k = 0; k < 3; ++k) EXPECT_LT(run.metrics.position[k].rmse, 0.02) << k;
  EXPECT_LT(run.metrics.attitude_angle.rmse, 1.0);
  EXPECT_LT(run.metrics.attitude_angle.max_abs, 3.0);
  EXPECT_EQ(run.status.alloc.pd_ticks, 0u);
}

}  // namespace
}  // namespace omav::simrun
