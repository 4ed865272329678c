// OCP-QP solver timing at the NMPC's size (NX = 19, NU = 6, N = 20): a cold solve, a warm solve
// after a 1 % change of x0, and one Riccati factorisation + solve (the prepared path),
// on a random instance with active boxes (the same construction as the unit tests); and the
// NMPC's own QPs with the rate bound active, generated reproducibly (issue 14): the closed-loop
// figure eight with ḟ ≤ 8 N/s on the rigid body (the test NmpcController.WarmStartNever...),
// keeping every tick's QP on which the warm start needed > 1 iteration.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include <vector>

#include "core/nmpc/nmpc_controller.hpp"
#include "core/qp/riccati_ipm.hpp"
#include "core/reference/harmonic_reference.hpp"

namespace {

using namespace omav::qp;
constexpr int NX = 19, NU = 6, N = 20;
using Qp = OcpQp<NX, NU, N>;
using Sol = OcpQpSolution<NX, NU, N>;

std::unique_ptr<Qp> make_qp(unsigned seed) {
  auto qp = std::make_unique<Qp>();
  qp->set_zero();
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = U(gen);
    return M;
  };
  constexpr int NZ = NX + NU;
  qp->x0 = 2.0 * rnd(NX, 1);
  Eigen::VectorXd x = qp->x0;
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::MatrixXd G = rnd(NZ, NZ);
    const Eigen::MatrixXd H = G * G.transpose() / NZ + 0.1 * Eigen::MatrixXd::Identity(NZ, NZ);
    qp->Q[i] = H.bottomRightCorner(NX, NX);
    qp->q[i] = 3.0 * rnd(NX, 1);
    if (k > 0)
      for (int j = 0; j < NX; j += 2) {
        qp->x_lb[i](j) = x(j) - 0.02 - 0.5 * std::abs(U(gen));
        qp->x_ub[i](j) = x(j) + 0.02 + 0.5 * std::abs(U(gen));
      }
    if (k < N) {
      qp->R[i] = H.topLeftCorner(NU, NU);
      qp->S[i] = H.topRightCorner(NU, NX);
      qp->r[i] = 3.0 * rnd(NU, 1);
      qp->A[i] = 0.9 * Eigen::MatrixXd::Identity(NX, NX) + 0.3 / std::sqrt(NX) * rnd(NX, NX);
      qp->B[i] = rnd(NX, NU);
      qp->b[i] = 0.1 * rnd(NX, 1);
      Eigen::VectorXd u(NU);
      for (int j = 0; j < NU; ++j) {
        qp->u_lb[i](j) = -0.3 - 0.2 * std::abs(U(gen));
        qp->u_ub[i](j) = 0.3 + 0.2 * std::abs(U(gen));
        u(j) = 0.25 * U(gen);
      }
      x = qp->A[i] * x + qp->B[i] * u + qp->b[i];
    }
  }
  return qp;
}

void BM_QpColdSolve(benchmark::State& state) {
  auto qp = make_qp(1);
  auto solver = std::make_unique<RiccatiIpm<NX, NU, N>>();
  auto sol = std::make_unique<Sol>();
  int it = 0;
  for (auto _ : state) it = solver->solve(*qp, *sol, WarmStart::kCold).iterations;
  state.counters["iterations"] = it;
}
BENCHMARK(BM_QpColdSolve)->Unit(benchmark::kMicrosecond);

void BM_QpWarmSolveAfterX0Change(benchmark::State& state) {
  auto qp = make_qp(1);
  auto solver = std::make_unique<RiccatiIpm<NX, NU, N>>();
  auto base = std::make_unique<Sol>();
  solver->solve(*qp, *base, WarmStart::kCold);
  auto sol = std::make_unique<Sol>();
  const auto x0 = qp->x0;
  qp->x0 = 1.01 * x0;
  int it = 0;
  for (auto _ : state) {
    *sol = *base;
    it = solver->solve(*qp, *sol, WarmStart::kPrimalDual).iterations;
  }
  state.counters["iterations"] = it;
}
BENCHMARK(BM_QpWarmSolveAfterX0Change)->Unit(benchmark::kMicrosecond);

void BM_QpPrepareThenOneIteration(benchmark::State& state) {
  // The RTI path when the boxes are inactive: prepare() (factorisation) + a 1-iteration solve.
  auto qp = make_qp(2);
  for (auto& v : qp->x_lb) v.setConstant(-kInf);
  for (auto& v : qp->x_ub) v.setConstant(kInf);
  for (auto& v : qp->u_lb) v.setConstant(-kInf);
  for (auto& v : qp->u_ub) v.setConstant(kInf);
  auto solver = std::make_unique<RiccatiIpm<NX, NU, N, 0>>();
  auto sol = std::make_unique<Sol>();
  for (auto _ : state) {
    solver->prepare(*qp, *sol);
    benchmark::DoNotOptimize(solver->solve(*qp, *sol, WarmStart::kPrepared).iterations);
  }
}
BENCHMARK(BM_QpPrepareThenOneIteration)->Unit(benchmark::kMicrosecond);

using NmpcQp = omav::nmpc::NmpcSolver<20>::Qp;
using NmpcSol = omav::nmpc::NmpcSolver<20>::QpSolution;
using NmpcIpm = omav::nmpc::NmpcSolver<20>::QpSolver;

const std::vector<NmpcQp>& rate_bound_qps() {
  static const std::vector<NmpcQp> qps = [] {
    using namespace omav;
    std::vector<NmpcQp> out;
    RigidBodyParams rb;
    rb.mass_kg = 4.5;
    rb.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
    nmpc::NmpcParams p;
    p.f_min_B_N = Vec3(-40.0, -40.0, -90.0);
    p.f_max_B_N = Vec3(40.0, 40.0, 90.0);
    p.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
    p.fdot_max_B_N_s = Vec3::Constant(8.0);
    auto c = nmpc::NmpcController::create(p, rb);
    HarmonicReferenceParams hp;
    hp.ramp_s = 3.0;
    hp.position_m[0] = {0.0, 1.0, 10.0};
    hp.position_m[1] = {0.0, 0.5, 5.0};
    hp.position_m[2] = {1.0, 0.0, 10.0};
    hp.euler_rad[0] = {0.0, 0.3, 10.0};
    hp.euler_rad[1] = {0.0, 0.2, 4.0};
    hp.euler_rad[2] = {0.0, 0.2, 5.0};
    const HarmonicReference ref(hp, "figure8");
    RigidBodyState s;
    s.p_W_m = Vec3(0.0, 0.0, 1.0);
    Wrench w = hover_wrench(rb, s.q_WB);
    WrenchTrajectory traj;
    for (int i = 0; i < 2000; ++i) {
      const double t = 0.01 * i;
      ControllerInput in;
      in.t_s = t;
      in.x = s;
      in.w_applied = w;
      in.ref = &ref;
      c->compute(in, traj);
      if (c->last_info().qp.iterations > 1)
        out.push_back(dynamic_cast<const nmpc::NmpcSolver<20>&>(c->solver()).qp());
      c->prepare(t + 0.01);
      for (int j = 0; j < 10; ++j) s = rigid_body_rk4(rb, s, traj.at(t + 0.001 * j + 0.0005), {}, 0.001);
      w = traj.at(t + 0.01);
    }
    return out;
  }();
  return qps;
}

// Cold solve of each dumped rate-bound QP in turn: CPU per solve, iterations, per iteration,
// largest KKT residual at exit.
void BM_NmpcRateBoundQpColdSolve(benchmark::State& state) {
  const auto& qps = rate_bound_qps();
  auto solver = std::make_unique<NmpcIpm>();
  omav::qp::QpOptions o;
  o.tol_stationarity = o.tol_equality = o.tol_complementarity = 1e-6;
  solver->set_options(o);
  auto sol = std::make_unique<NmpcSol>();
  std::size_t i = 0;
  double iters = 0.0, solves = 0.0, kkt_max = 0.0;
  for (auto _ : state) {
    const QpInfo info = solver->solve(qps[i], *sol, WarmStart::kCold);
    iters += info.iterations;
    solves += 1.0;
    kkt_max = std::fmax(kkt_max, info.kkt_residual());
    i = (i + 1) % qps.size();
  }
  state.counters["qps"] = static_cast<double>(qps.size());
  state.counters["iterations_mean"] = iters / solves;
  state.counters["kkt_max"] = kkt_max;
  state.counters["us_per_iteration"] = benchmark::Counter(
      iters * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_NmpcRateBoundQpColdSolve)->Unit(benchmark::kMicrosecond);

// One Riccati factorisation (prepare(): warm-start initialisation, O(N·NZ), plus the
// factorisation) of the dumped rate-bound QPs, the NMPC's solver (integrator-row hint NI = 6).
void BM_NmpcRateBoundQpFactorisation(benchmark::State& state) {
  const auto& qps = rate_bound_qps();
  auto solver = std::make_unique<NmpcIpm>();
  auto sol = std::make_unique<NmpcSol>();
  solver->solve(qps[0], *sol, WarmStart::kCold);
  std::size_t i = 0;
  for (auto _ : state) {
    solver->prepare(qps[i], *sol);
    benchmark::DoNotOptimize(sol.get());
    i = (i + 1) % qps.size();
  }
}
BENCHMARK(BM_NmpcRateBoundQpFactorisation)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
