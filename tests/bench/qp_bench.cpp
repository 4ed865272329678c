// OCP-QP solver timing at the NMPC's size (NX = 19, NU = 6, N = 20): a cold solve, a warm solve
// after a 1 % change of x0, and one Riccati factorisation + solve (the prepared path),
// on a random instance with active boxes (the same construction as the unit tests).
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "core/qp/riccati_ipm.hpp"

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

}  // namespace

BENCHMARK_MAIN();
