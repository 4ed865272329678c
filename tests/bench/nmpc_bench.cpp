// NMPC timing (issue 3): prepare(), feedback() (= compute()) and the full step, p50/p99/max,
// measured one call at a time over a closed-loop figure eight (20 s at 100 Hz on the
// rigid-body plant, so the QP sees the active sets and warm starts of a real flight), plus
// sizeof the solver. Run: build/tests/nmpc_bench (single-threaded; pin with taskset -c 1).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "core/nmpc/nmpc_controller.hpp"
#include "core/reference/harmonic_reference.hpp"

namespace {

using namespace omav;
using Clock = std::chrono::steady_clock;

HarmonicReference figure_eight() {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return HarmonicReference(p, "figure8");
}

struct Stats {
  double p50, p99, max;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {at(0.5), at(0.99), v.back()};
}

void report(benchmark::State& state, const char* name, const std::vector<double>& us) {
  const Stats s = stats(us);
  state.counters[std::string(name) + "_p50_us"] = s.p50;
  state.counters[std::string(name) + "_p99_us"] = s.p99;
  state.counters[std::string(name) + "_max_us"] = s.max;
}

void BM_NmpcFigureEight(benchmark::State& state) {
  RigidBodyParams rb;
  rb.mass_kg = 4.5;
  rb.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  nmpc::NmpcParams p;
  p.horizon_steps = static_cast<int>(state.range(0));
  p.f_min_B_N = Vec3(-40.0, -40.0, -90.0);
  p.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  p.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  auto c = nmpc::NmpcController::create(p, rb);
  const HarmonicReference ref = figure_eight();
  std::vector<double> t_prep, t_fb, t_full, qp_it;
  const int steps = 2000;
  t_prep.reserve(steps);
  t_fb.reserve(steps);
  t_full.reserve(steps);
  qp_it.reserve(steps);
  for (auto _ : state) {
    RigidBodyState s;
    s.p_W_m = Vec3(0.0, 0.0, 1.0);
    Wrench w_applied = hover_wrench(rb, s.q_WB);
    WrenchTrajectory traj;
    ControllerInput in;
    in.ref = &ref;
    in.t_s = 0.0;
    in.x = s;
    in.w_applied = w_applied;
    c->reset(in);
    c->prepare(0.0);
    for (int i = 0; i < steps; ++i) {
      const double t = 0.01 * i;
      in.t_s = t;
      in.x = s;
      in.w_applied = w_applied;
      const auto t0 = Clock::now();
      c->compute(in, traj);
      const auto t1 = Clock::now();
      c->prepare(t + 0.01);
      const auto t2 = Clock::now();
      t_fb.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      t_prep.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      t_full.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
      qp_it.push_back(c->last_info().qp.iterations);
      for (int j = 0; j < 10; ++j) {
        s = rigid_body_rk4(rb, s, traj.at(t + 0.001 * j + 0.0005), {}, 0.001);
      }
      w_applied = traj.at(t + 0.01);
    }
  }
  report(state, "prepare", t_prep);
  report(state, "feedback", t_fb);
  report(state, "full", t_full);
  const Stats it = stats(qp_it);
  state.counters["qp_iter_p50"] = it.p50;
  state.counters["qp_iter_max"] = it.max;
  state.counters["sizeof_solver_kB"] =
      (p.horizon_steps == 20 ? sizeof(nmpc::NmpcSolver<20>) : sizeof(nmpc::NmpcSolver<10>)) / 1024.0;
  state.counters["not_converged"] = c->not_converged_count();
  state.counters["failed"] = c->failed_count();
}
BENCHMARK(BM_NmpcFigureEight)->Arg(20)->Arg(10)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
