// Instruction-count driver for the Riccati interior-point solver (issue 14 item 1), for
// `valgrind --tool=callgrind`, whose counts do not depend on the machine's load:
//
//   qp_instr_driver MODE REPS
//     MODE factorise: REPS × prepare() (warm initialisation + one Riccati factorisation)
//     MODE solve:     REPS × a cold solve (prints the iteration count)
//     MODE none:      set-up only (subtract it: (count(REPS) − count(0)) / REPS)
//     MODE time:      REPS × each of the two, timed natively: thread-CPU p50 / p90 (µs) of one
//                     factorisation and of one cold solve divided by its iterations
//
// on a QP of the NMPC's size and structure (NX = 19, NU = 6, N = 20; the first 6 rows of A are
// [I 0] and of B [Δt·I 0]; diagonal R, S = 0; boxes on u and on the 6 integrator states,
// active at the optimum), built from a fixed seed, solved by the NMPC's solver type
// RiccatiIpm<19, 6, 20, 6, 0, 6> (or, with OMAV_DRIVER_GENERIC defined, by the hint-free
// RiccatiIpm<19, 6, 20>). Header-only, so it compiles against any tree's core/qp:
//
//   g++ -O3 -DNDEBUG -std=c++17 -I<tree> -I/usr/include/eigen3 tests/bench/qp_instr_driver.cpp -o d
//   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out ./d factorise 20
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <vector>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>

#include "core/qp/riccati_ipm.hpp"

namespace {

using namespace omav::qp;
constexpr int NX = 19, NU = 6, N = 20, NI = 6;
using Qp = OcpQp<NX, NU, N>;
using Sol = OcpQpSolution<NX, NU, N>;
#ifdef OMAV_DRIVER_GENERIC
using Solver = RiccatiIpm<NX, NU, N>;
#elif defined(OMAV_DRIVER_HINTS)
using Solver = OMAV_DRIVER_HINTS;
#else
using Solver = RiccatiIpm<NX, NU, N, NI, 0, 6>;
#endif

void make_qp(Qp& qp, unsigned seed) {
  qp.set_zero();
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  constexpr double dt = 0.05;
  Eigen::Matrix<double, NX, 1> x;
  for (int j = 0; j < NX; ++j) x(j) = j < NI ? 0.25 * U(gen) : U(gen);  // inside the boxes
  qp.x0 = x;
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    Eigen::Matrix<double, NX, NX> G;
    for (int r = 0; r < NX; ++r)
      for (int c = 0; c < NX; ++c) G(r, c) = U(gen);
    qp.Q[i] = G * G.transpose() / NX + 0.1 * Eigen::Matrix<double, NX, NX>::Identity();
    for (int j = 0; j < NX; ++j) qp.q[i](j) = U(gen);
    if (k > 0)
      for (int j = 0; j < NI; ++j) {
        qp.x_lb[i](j) = -0.3 - 0.2 * std::abs(U(gen));
        qp.x_ub[i](j) = 0.3 + 0.2 * std::abs(U(gen));
      }
    if (k == N) break;
    qp.A[i].setIdentity();
    for (int r = NI; r < NX; ++r)
      for (int c = 0; c < NX; ++c)
        if (U(gen) > 0.1) qp.A[i](r, c) += 0.2 * dt * U(gen);
    qp.B[i].setZero();
    for (int j = 0; j < NU; ++j) qp.B[i](j, j) = dt;
    for (int r = NI; r < NX; ++r)
      for (int c = 0; c < NU; ++c) qp.B[i](r, c) = 0.5 * dt * dt * U(gen);
    qp.R[i].setZero();
    for (int j = 0; j < NU; ++j) qp.R[i](j, j) = 0.01 + 0.1 * std::abs(U(gen));
    qp.S[i].setZero();
    for (int j = 0; j < NU; ++j) {
      qp.r[i](j) = 3.0 * U(gen);
      qp.u_lb[i](j) = -1.0 - 0.5 * std::abs(U(gen));
      qp.u_ub[i](j) = 1.0 + 0.5 * std::abs(U(gen));
    }
    for (int j = 0; j < NX; ++j) qp.b[i](j) = 0.01 * U(gen);
  }
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

void print_percentiles(const char* what, std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  const auto at = [&v](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  std::printf("%s thread-CPU p50 %.1f us, p90 %.1f us (%zu runs)\n", what, at(0.5), at(0.9), v.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s factorise|solve|none REPS\n", argv[0]);
    return 2;
  }
  const int reps = std::atoi(argv[2]);
  auto qp = std::make_unique<Qp>();
  make_qp(*qp, 5);
  auto solver = std::make_unique<Solver>();
  auto sol = std::make_unique<Sol>();
  const QpInfo first = solver->solve(*qp, *sol, WarmStart::kCold);
  double sum = 0.0;
  int iterations = first.iterations;
  if (std::strcmp(argv[1], "factorise") == 0) {
    for (int r = 0; r < reps; ++r) {
      solver->prepare(*qp, *sol);
      sum += sol->s_lb[1](0);
    }
  } else if (std::strcmp(argv[1], "time") == 0) {
    std::vector<double> tf, ti;
    for (int r = 0; r < reps; ++r) {
      const double t0 = thread_cpu_us();
      solver->prepare(*qp, *sol);
      const double t1 = thread_cpu_us();
      const QpInfo info = solver->solve(*qp, *sol, WarmStart::kCold);
      const double t2 = thread_cpu_us();
      tf.push_back(t1 - t0);
      ti.push_back((t2 - t1) / info.iterations);
      sum += sol->u[0](0);
    }
    print_percentiles("factorisation (prepare)", tf);
    print_percentiles("IPM iteration (cold solve / iterations)", ti);
  } else if (std::strcmp(argv[1], "solve") == 0) {
    for (int r = 0; r < reps; ++r) {
      const QpInfo info = solver->solve(*qp, *sol, WarmStart::kCold);
      iterations = info.iterations;
      sum += sol->u[0](0);
    }
  }
  double u0 = 0.0;
  for (int k = 0; k < N; ++k) u0 += sol->u[static_cast<std::size_t>(k)].sum();
  std::printf("status %s iterations %d kkt %.3g checksum %.12g %g\n", to_string(first.status),
              iterations, first.kkt_residual(), u0, sum);
  return 0;
}
