// Disturbance EKF timing (issue 4): predict() (one 5 ms step: RK4 + variational RK4 + Q_d +
// F P Fᵀ), update_pose() and update_twist() (6-dof gate, Joseph form), and the 200 Hz
// allocation-step total (predict + pose + twist), p50/p99/max, measured one call at a time
// in the closed-loop hover harness (sensor noise, constant disturbances, 5 % mass mismatch).
// Wall-clock and thread-CPU percentiles. Run: build/tests/ekf_bench (pin with taskset -c 1).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "sim_hal/hover/hover_sim.hpp"

namespace {

using namespace omav;
using Clock = std::chrono::steady_clock;

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}
double wall_us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

void report(benchmark::State& state, const std::string& name, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
  state.counters[name + "_p50_us"] = at(0.5);
  state.counters[name + "_p99_us"] = at(0.99);
  state.counters[name + "_max_us"] = us.back();
}

void BM_EkfHoverLoop(benchmark::State& state) {
  ekfsim::HoverSimConfig c;
  c.model.mass_kg = 4.5;
  c.model.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  c.mass_factor = 1.05;
  c.d_true.df_W_N = Vec3(1.0, -0.5, -2.0);
  c.d_true.dtau_B_Nm = Vec3(0.0, 0.0, 0.5);
  const int steps = 4000;  // 20 s at 200 Hz
  std::vector<double> pred, pose, twist, total, cpu_pred, cpu_total;
  for (auto* v : {&pred, &pose, &twist, &total, &cpu_pred, &cpu_total}) v->reserve(steps);
  for (auto _ : state) {
    ekfsim::HoverSim sim(c);  // plant + controller run outside the timed calls
    DisturbanceEkf ekf(c.model, c.ekf);
    ekf.reset(RigidBodyState{});
    for (int k = 0; k < steps; ++k) {
      sim.step();
      const RigidBodyState& z = sim.truth().x;  // exact samples: the cost does not depend on noise
      const double c0 = thread_cpu_us();
      const auto t0 = Clock::now();
      ekf.predict(sim.commanded(), c.dt_s);
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_us();
      ekf.update_pose(z.p_W_m, z.q_WB);
      const auto t2 = Clock::now();
      ekf.update_twist(z.v_B_m_s, z.w_B_rad_s);
      const auto t3 = Clock::now();
      const double c3 = thread_cpu_us();
      benchmark::DoNotOptimize(ekf.disturbance());
      if (pred.size() < static_cast<std::size_t>(steps)) {
        pred.push_back(wall_us(t0, t1));
        pose.push_back(wall_us(t1, t2));
        twist.push_back(wall_us(t2, t3));
        total.push_back(wall_us(t0, t3));
        cpu_pred.push_back(c1 - c0);
        cpu_total.push_back(c3 - c0);
      }
    }
  }
  report(state, "predict", pred);
  report(state, "update_pose", pose);
  report(state, "update_twist", twist);
  report(state, "step_total", total);
  report(state, "cpu_predict", cpu_pred);
  report(state, "cpu_step_total", cpu_total);
}
BENCHMARK(BM_EkfHoverLoop)->Iterations(1)->Unit(benchmark::kMillisecond);

// Throughput of predict() alone (mean, Google Benchmark's own statistics).
void BM_EkfPredict(benchmark::State& state) {
  RigidBodyParams m;
  m.mass_kg = 4.5;
  m.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  DisturbanceEkf ekf(m, DisturbanceEkfParams{});
  ekf.reset(RigidBodyState{});
  const Wrench w = hover_wrench(m, Quat::Identity());
  for (auto _ : state) {
    ekf.predict(w, 0.005);
    benchmark::DoNotOptimize(ekf.covariance().data());
  }
}
BENCHMARK(BM_EkfPredict);

}  // namespace

BENCHMARK_MAIN();
