// Cost of the reference planners (issue 12): GotoReference::plan() for the 2 m / 90° go-to
// from hover and from a moving figure-eight sample, BlendedReference::plan() onto a new
// trajectory, and one evaluate() of a go-to. Thread-CPU percentiles, one call at a time, and
// the evaluation counts against the stated worst case (kPlanMaxEvaluations).
// Run: build/tests/reference_plan_bench (pin with taskset -c 1). Instruction counts:
//   valgrind --tool=callgrind --toggle-collect='omav::GotoReference::plan*'
//     build/tests/reference_plan_bench --benchmark_filter=GotoFromHover (one command line)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <string>
#include <vector>

#include "core/reference/blended_reference.hpp"
#include "core/reference/goto_reference.hpp"
#include "core/reference/harmonic_reference.hpp"

namespace {

using namespace omav;

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

void report(benchmark::State& state, const std::string& name, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
  state.counters[name + "_p50_us"] = at(0.5);
  state.counters[name + "_p99_us"] = at(0.99);
  state.counters[name + "_max_us"] = us.back();
}

// config/omav.yaml: vehicle and nmpc.bounds.
RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return P;
}
WrenchBounds bounds() {
  WrenchBounds b;
  b.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  b.f_min_B_N = -b.f_max_B_N;
  b.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  b.fdot_max_B_N_s = Vec3::Constant(200.0);
  b.taudot_max_B_Nm_s = Vec3::Constant(40.0);
  return b;
}
HarmonicReference figure8() {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return HarmonicReference(p);
}

template <typename Plan>
void run(benchmark::State& state, const std::string& name, Plan plan) {
  std::vector<double> us;
  us.reserve(1000);
  int evaluations = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_us();
    const ReferencePlan p = plan();
    us.push_back(thread_cpu_us() - c0);
    evaluations = p.evaluations;
    benchmark::DoNotOptimize(p.duration_s);
  }
  report(state, name, us);
  state.counters["evaluations"] = evaluations;
  state.counters["max_evaluations"] = kPlanMaxEvaluations;
}

void BM_GotoFromHover(benchmark::State& state) {
  ReferencePoint hover;
  hover.p_W_m = Vec3(0.0, 0.0, 1.0);
  GotoReference g;
  run(state, "plan", [&] {
    return g.plan(hover, 0.0, Vec3(2.0, 0.0, 1.0), quat_from_euler_zyx(1.5707963267948966, 0, 0),
                  model(), bounds(), ReferencePlanParams{});
  });
}
BENCHMARK(BM_GotoFromHover)->Iterations(500);

void BM_GotoFromFigureEight(benchmark::State& state) {
  const HarmonicReference f8 = figure8();
  const ReferencePoint start = f8.evaluate(6.3);
  GotoReference g;
  run(state, "plan", [&] {
    return g.plan(start, 6.3, Vec3(-1.0, 1.5, 2.0), quat_from_euler_zyx(-2.0, 0.3, -0.2),
                  model(), bounds(), ReferencePlanParams{});
  });
}
BENCHMARK(BM_GotoFromFigureEight)->Iterations(500);

void BM_BlendOntoFigureEight(benchmark::State& state) {
  const HarmonicReference f8 = figure8();
  ReferencePoint hover;
  hover.p_W_m = Vec3(0.2, -0.1, 1.1);
  BlendedReference b;
  run(state, "plan", [&] {
    return b.plan(hover, f8, 2.0, model(), bounds(), ReferencePlanParams{});
  });
}
BENCHMARK(BM_BlendOntoFigureEight)->Iterations(500);

void BM_GotoEvaluate(benchmark::State& state) {
  ReferencePoint hover;
  hover.p_W_m = Vec3(0.0, 0.0, 1.0);
  GotoReference g;
  g.set(hover, 0.0, Vec3(2.0, 0.0, 1.0), quat_from_euler_zyx(1.5707963267948966, 0, 0), 1.5);
  std::vector<double> us;
  us.reserve(20000);
  double t = 0.0;
  for (auto _ : state) {
    const double c0 = thread_cpu_us();
    for (int k = 0; k < 100; ++k) benchmark::DoNotOptimize(g.evaluate(t + 0.01 * k));
    us.push_back((thread_cpu_us() - c0) / 100.0);
    t = t > 1.0 ? 0.0 : t + 0.001;
  }
  report(state, "evaluate", us);
}
BENCHMARK(BM_GotoEvaluate)->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
