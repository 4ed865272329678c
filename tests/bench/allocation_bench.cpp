// Allocation timing (issue 16, item 4): Allocator::allocate() with the pseudo-inverse (eq. 7)
// and with the min-power null-space stage (min_power_allocation.hpp), one call at a time,
// the two alternating on the same wrench sequence in the same run (thread CPU, p50/p99/max).
// The wrenches: a slowly varying random walk inside the paper vehicle's envelope (force
// ±25 N lateral, 30..80 N vertical, torque ±4 N m), one per 5 ms tick, so the min-power stage
// runs warm-started as in flight. Also the mean shaft power of each and the ticks saturated.
// Run: build/tests/allocation_bench (pin with taskset -c 1).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"

namespace {

using namespace omav;

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

void report(benchmark::State& state, const std::string& name, std::vector<double> ns) {
  std::sort(ns.begin(), ns.end());
  auto at = [&](double q) { return ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]; };
  state.counters[name + "_p50_us"] = at(0.5) * 1e-3;
  state.counters[name + "_p99_us"] = at(0.99) * 1e-3;
  state.counters[name + "_max_us"] = ns.back() * 1e-3;
}

PlatformGeometry dodecacopter() {
  RotorModel r;
  r.thrust_coeff_N_s2 = 1.0e-5;
  r.drag_coeff_Nm_s2 = 1.6e-7;
  r.speed_max_rad_s = 1000.0;
  return radial_geometry(RadialLayout{}, r, 3.0);
}

void BM_AllocationPinvVsMinPower(benchmark::State& state) {
  const PlatformGeometry g = dodecacopter();
  AllocationParams mp;
  mp.method = AllocationMethod::kMinPower;
  const int ticks = 20000;  // 100 s at 200 Hz
  std::vector<double> t_pinv, t_mp;
  t_pinv.reserve(ticks);
  t_mp.reserve(ticks);
  double P_pinv = 0.0, P_mp = 0.0;
  int sat_pinv = 0, sat_mp = 0;
  for (auto _ : state) {
    Allocator a_pinv(g), a_mp(g, mp);
    std::mt19937 rng(1);
    std::normal_distribution<double> step(0.0, 1.0);
    Vec6 w;
    w << 0, 0, 44.1, 0, 0, 0;
    const Vec6 lo = (Vec6() << -25, -25, 30, -4, -4, -2.5).finished();
    const Vec6 hi = (Vec6() << 25, 25, 80, 4, 4, 2.5).finished();
    const Vec6 sigma = (Vec6() << 0.3, 0.3, 0.4, 0.05, 0.05, 0.03).finished();
    AllocationResult r;
    t_pinv.clear();
    t_mp.clear();
    P_pinv = P_mp = 0.0;
    sat_pinv = sat_mp = 0;
    for (int k = 0; k < ticks; ++k) {
      for (int j = 0; j < 6; ++j) w(j) = std::clamp(w(j) + sigma(j) * step(rng), lo(j), hi(j));
      const Wrench wr{w.head<3>(), w.tail<3>()};
      double c0 = thread_cpu_ns();
      a_pinv.allocate(wr, Vec6::Zero(), r);
      double c1 = thread_cpu_ns();
      t_pinv.push_back(c1 - c0);
      P_pinv += r.rotor_power_W;
      sat_pinv += r.saturated;
      c0 = thread_cpu_ns();
      a_mp.allocate(wr, Vec6::Zero(), r);
      c1 = thread_cpu_ns();
      t_mp.push_back(c1 - c0);
      P_mp += r.rotor_power_W;
      sat_mp += r.saturated;
      benchmark::DoNotOptimize(r);
    }
  }
  report(state, "pinv", t_pinv);
  report(state, "min_power", t_mp);
  state.counters["pinv_mean_power_W"] = P_pinv / ticks;
  state.counters["min_power_mean_power_W"] = P_mp / ticks;
  state.counters["pinv_saturated_ticks"] = sat_pinv;
  state.counters["min_power_saturated_ticks"] = sat_mp;
}
BENCHMARK(BM_AllocationPinvVsMinPower)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
