// NMPC timing (issue 3): prepare(), feedback() (= compute()) and the full step, p50/p99/max,
// measured one call at a time over a closed-loop figure eight (20 s at 100 Hz on the
// rigid-body plant, so the QP sees the active sets and warm starts of a real flight), plus
// sizeof the solver, with the shipped config/omav.yaml (vehicle and nmpc sections).
// Run from the repository root: build/tests/nmpc_bench (single-threaded; taskset -c 1).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include "app/config/nmpc_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "core/nmpc/nmpc_controller.hpp"
#include "core/reference/harmonic_reference.hpp"

namespace {

using namespace omav;
using Clock = std::chrono::steady_clock;

// CPU time of this thread [µs]: what the step costs, without preemption by other processes
// (the development machine is shared); wall-clock percentiles are reported next to it.
double thread_cpu_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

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
  // The shipped configuration (run from the repository root).
  const config::YamlNode root = config::YamlNode::load_file("config/omav.yaml");
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  const RigidBodyParams rb = vehicle.body;
  nmpc::NmpcParams p = config::parse_nmpc(root, vehicle.limits);
  p.horizon_steps = static_cast<int>(state.range(0));
  p.qp_warm_start_min = std::pow(10.0, -static_cast<double>(state.range(1)));
  if (state.range(2) > 0) p.fdot_max_B_N_s = Vec3::Constant(static_cast<double>(state.range(2)));
  p.qp_feedback_budget_us = static_cast<double>(state.range(3));
  const bool env = state.range(4) > 0;
  if (env) {  // issue 16: the actuator envelope's rows beside the boxes
    p.wrench_constraints = nmpc::WrenchConstraints::kEnvelope;
    p.envelope = nmpc::make_wrench_envelope(vehicle.geometry, p.envelope.options);
  }
  auto c = nmpc::NmpcController::create(p, rb);
  // Deadline clock: this thread's CPU time (the budget is what the figures below measure).
  c->set_clock([](void*) noexcept { return thread_cpu_us(); }, nullptr);
  const HarmonicReference ref = figure_eight();
  std::vector<double> t_prep, t_fb, t_full, qp_it, c_prep, c_fb, c_full, per_it;
  double kkt_solved_max = 0.0, kkt_early_max = 0.0;
  per_it.reserve(2000);
  const int steps = 2000;
  t_prep.reserve(steps);
  t_fb.reserve(steps);
  t_full.reserve(steps);
  qp_it.reserve(steps);
  c_prep.reserve(steps);
  c_fb.reserve(steps);
  c_full.reserve(steps);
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
      const double c0 = thread_cpu_us();
      const auto t0 = Clock::now();
      c->compute(in, traj);
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_us();
      c->prepare(t + 0.01);
      const auto t2 = Clock::now();
      const double c2 = thread_cpu_us();
      c_fb.push_back(c1 - c0);
      c_prep.push_back(c2 - c1);
      c_full.push_back(c2 - c0);
      t_fb.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      t_prep.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      t_full.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
      qp_it.push_back(c->last_info().qp.iterations);
      if (c->last_info().qp.iterations > 0) {
        per_it.push_back((c1 - c0) / c->last_info().qp.iterations);
        if (c->last_info().qp.status == qp::QpStatus::kSolved)
          kkt_solved_max = std::fmax(kkt_solved_max, c->last_info().qp.kkt_residual());
        else
          kkt_early_max = std::fmax(kkt_early_max, c->last_info().qp.kkt_residual());
      }
      for (int j = 0; j < 10; ++j) {
        s = rigid_body_rk4(rb, s, traj.at(t + 0.001 * j + 0.0005), {}, 0.001);
      }
      w_applied = traj.at(t + 0.01);
    }
  }
  report(state, "prepare", t_prep);
  report(state, "feedback", t_fb);
  report(state, "full", t_full);
  report(state, "cpu_prepare", c_prep);
  report(state, "cpu_feedback", c_fb);
  report(state, "cpu_full", c_full);
  const Stats it = stats(qp_it);
  state.counters["qp_iter_p50"] = it.p50;
  state.counters["qp_iter_max"] = it.max;
  state.counters["sizeof_solver_kB"] =
      static_cast<double>(
          env ? (p.horizon_steps == 20 ? sizeof(nmpc::NmpcSolver<20, nmpc::kEnvelopeRows>)
                                       : sizeof(nmpc::NmpcSolver<10, nmpc::kEnvelopeRows>))
              : (p.horizon_steps == 20 ? sizeof(nmpc::NmpcSolver<20>) : sizeof(nmpc::NmpcSolver<10>))) /
      1024.0;
  state.counters["not_converged"] = c->not_converged_count();
  state.counters["failed"] = c->failed_count();
  state.counters["qp_iter_p99"] = it.p99;
  report(state, "cpu_feedback_per_iteration", per_it);
  state.counters["deadline_exits"] = c->deadline_count();
  state.counters["kkt_max_solved"] = kkt_solved_max;  // ≤ qp_tolerance by construction
  state.counters["kkt_max_early_exit"] = kkt_early_max;
}
// Args: N, −log10 of the QP warm-start multiplier floor (qp_warm_start_min), force-rate bound
// [N/s] (0: the config's), feedback time budget [µs of thread CPU] (0: none, only the
// iteration cap), wrench constraints (0: box, 1: box and actuator envelope, issue 16). The
// 8 N/s cases make the rate bound active on the figure eight.
BENCHMARK(BM_NmpcFigureEight)
    ->Args({20, 8, 0, 0, 0})  // shipped solver options, no budget
    ->Args({20, 8, 0, 0, 1})
    ->Args({20, 8, 0, 200, 0})
    ->Args({10, 8, 0, 0, 0})
    ->Args({20, 8, 8, 0, 0})
    ->Args({20, 8, 8, 0, 1})
    ->Args({20, 8, 8, 200, 0})  // shipped budget 200 µs
    ->Args({20, 8, 8, 200, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
