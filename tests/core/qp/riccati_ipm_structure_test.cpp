// The structure hints of RiccatiIpm (NI integrator rows, kIntegratorInputs, kZeroS,
// kDiagonalR, NGX) and the fixed-size kernels behind the factorisation (issue 14 item 1):
// every hinted path must give the hint-free generic solver's iterates to rounding, and a QP
// that breaks a hint must be recognised as such (satisfies_structure), since the hinted
// solver does not look at what a hint declares zero.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <random>

#include "core/qp/fixed_kernels.hpp"
#include "core/qp/riccati_ipm.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::qp {
namespace {

constexpr unsigned kAllHints = kIntegratorInputs | kZeroS | kDiagonalR;

// Random feasible OCP-QP with the NMPC's structure: A_k = [I 0; A_b] in its first NI rows,
// B_k = [diag(β) 0; B_b], S = 0, diagonal R, boxes on u and on the integrator states placed
// around a simulated trajectory (some of them tight, so they are active at the optimum);
// with NG > 0 also general rows on [u; x_0..NGX) around the same trajectory.
template <int NX, int NU, int N, int NI, int NG = 0, int NGX = NX>
void structured_qp(OcpQp<NX, NU, N, NG>& qp, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  qp.set_zero();
  constexpr double dt = 0.05;
  Eigen::Matrix<double, NX, 1> x;
  for (int j = 0; j < NX; ++j) x(j) = U(gen);
  qp.x0 = x;
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    Eigen::Matrix<double, NX, NX> G;
    for (int r = 0; r < NX; ++r)
      for (int c = 0; c < NX; ++c) G(r, c) = U(gen);
    qp.Q[i] = G * G.transpose() / NX + 0.1 * Eigen::Matrix<double, NX, NX>::Identity();
    for (int j = 0; j < NX; ++j) qp.q[i](j) = 2.0 * U(gen);
    Eigen::Matrix<double, NU, 1> u;
    for (int j = 0; j < NU; ++j) u(j) = 0.5 * U(gen);
    if (k > 0)
      for (int j = 0; j < NI; ++j) {
        qp.x_lb[i](j) = x(j) - 0.01 - 0.05 * std::abs(U(gen));
        qp.x_ub[i](j) = x(j) + 0.01 + 0.05 * std::abs(U(gen));
      }
    if constexpr (NG > 0) {
      for (int r = 0; r < NG; ++r) {
        for (int c = 0; c < NGX; ++c) qp.Dx[i](r, c) = U(gen);
        if (k < N)
          for (int c = 0; c < NU; ++c) qp.Du[i](r, c) = U(gen);
      }
      Eigen::Matrix<double, NG, 1> g = qp.Dx[i] * x;
      if (k < N) g += qp.Du[i] * u;
      if (k > 0)
        for (int r = 0; r < NG; ++r) {
          qp.d_lb[i](r) = g(r) - 0.02 - 0.2 * std::abs(U(gen));
          qp.d_ub[i](r) = g(r) + 0.02 + 0.2 * std::abs(U(gen));
        }
    }
    if (k == N) break;
    qp.A[i].setIdentity();
    for (int r = NI; r < NX; ++r)
      for (int c = 0; c < NX; ++c) qp.A[i](r, c) += 0.3 * dt * U(gen);
    qp.B[i].setZero();
    for (int j = 0; j < NI; ++j) qp.B[i](j, j) = dt * (1.0 + 0.1 * U(gen));
    for (int r = NI; r < NX; ++r)
      for (int c = 0; c < NU; ++c) qp.B[i](r, c) = dt * U(gen);
    for (int j = 0; j < NU; ++j) {
      qp.R[i](j, j) = 0.05 + 0.5 * std::abs(U(gen));
      qp.r[i](j) = U(gen);
      qp.u_lb[i](j) = u(j) - 0.02 - 0.3 * std::abs(U(gen));
      qp.u_ub[i](j) = u(j) + 0.02 + 0.3 * std::abs(U(gen));
    }
    for (int j = 0; j < NX; ++j) qp.b[i](j) = 0.01 * U(gen);
    x = qp.A[i] * x + qp.B[i] * u + qp.b[i];
  }
}

// Largest difference of two iterates (primal, π, slacks and multipliers), relative to 1 + the
// iterate's size.
template <class Sol, int N>
double iterate_difference(const Sol& a, const Sol& b) {
  double d = 0.0;
  auto cmp = [&d](const auto& x, const auto& y) {
    const double scale = 1.0 + x.template lpNorm<Eigen::Infinity>();
    d = std::fmax(d, (x - y).template lpNorm<Eigen::Infinity>() / scale);
  };
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    cmp(a.x[i], b.x[i]);
    cmp(a.lam_lb[i], b.lam_lb[i]);
    cmp(a.lam_ub[i], b.lam_ub[i]);
    cmp(a.s_lb[i], b.s_lb[i]);
    cmp(a.s_ub[i], b.s_ub[i]);
    if (k < N) {
      cmp(a.u[i], b.u[i]);
      cmp(a.pi[i], b.pi[i]);
    }
  }
  return d;
}

// The hinted and the generic solver from the same start, iteration by iteration (a solve
// capped at `it` iterations ends with the it-th iterate, projected onto the boxes the same way
// by both): the iterates must agree to 1e-9 (relative), since the two differ only in the
// linear algebra of each Newton step; then both solve to convergence and agree to 1e-7. The
// RTI path too: prepare() on one common solution, then only x0 changes.
template <class Hinted, class Generic, int N>
void expect_same_as_generic(typename Generic::Qp& qp, int* active) {
  using Sol = typename Generic::Solution;
  ASSERT_TRUE(Hinted::satisfies_structure(qp));
  QpOptions opt;
  opt.tol_stationarity = opt.tol_equality = opt.tol_complementarity = 1e-10;
  auto h = std::make_unique<Hinted>(opt);
  auto g = std::make_unique<Generic>(opt);
  auto sh = std::make_unique<Sol>();
  auto sg = std::make_unique<Sol>();
  for (int it : {1, 2, 4, 7}) {
    opt.max_iterations = it;
    h->set_options(opt);
    g->set_options(opt);
    const QpInfo ih = h->solve(qp, *sh, WarmStart::kCold);
    const QpInfo ig = g->solve(qp, *sg, WarmStart::kCold);
    EXPECT_EQ(ih.iterations, ig.iterations);
    EXPECT_LE((iterate_difference<Sol, N>(*sh, *sg)), 1e-9) << "after " << it << " iterations";
  }
  opt.max_iterations = 60;
  h->set_options(opt);
  g->set_options(opt);
  ASSERT_EQ(g->solve(qp, *sg, WarmStart::kCold).status, QpStatus::kSolved);
  ASSERT_EQ(h->solve(qp, *sh, WarmStart::kCold).status, QpStatus::kSolved);
  EXPECT_LE((iterate_difference<Sol, N>(*sh, *sg)), 1e-7);
  for (int k = 1; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    for (int j = 0; j < Generic::NZ; ++j)
      *active += (sg->lam_lb[i](j) > 1e-3) + (sg->lam_ub[i](j) > 1e-3);
  }
  qp.x0 *= 1.02;
  for (int it : {1, 3}) {
    opt.max_iterations = it;
    h->set_options(opt);
    g->set_options(opt);
    *sh = *sg;
    auto start = std::make_unique<Sol>(*sg);
    h->prepare(qp, *sh);
    g->prepare(qp, *start);
    const QpInfo ph = h->solve(qp, *sh, WarmStart::kPrepared);
    const QpInfo pg = g->solve(qp, *start, WarmStart::kPrepared);
    EXPECT_EQ(ph.iterations, pg.iterations);
    EXPECT_LE((iterate_difference<Sol, N>(*sh, *start)), 1e-9) << "prepared, " << it;
  }
}

TEST(RiccatiIpmStructure, NmpcShapedHintsGiveTheGenericSolutionOnRandomQps) {
  // The NMPC's solver type (NI = 6 integrator rows, B's integrator rows Δt·I, S = 0,
  // diagonal R) and each hint alone, against the solver that assumes nothing.
  constexpr int NX = 19, NU = 6, N = 20, NI = 6;
  using Generic = RiccatiIpm<NX, NU, N>;
  int active = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    auto qp = std::make_unique<OcpQp<NX, NU, N>>();
    structured_qp<NX, NU, N, NI>(*qp, seed);
    auto q1 = std::make_unique<OcpQp<NX, NU, N>>(*qp);
    auto q2 = std::make_unique<OcpQp<NX, NU, N>>(*qp);
    auto q3 = std::make_unique<OcpQp<NX, NU, N>>(*qp);
    auto q4 = std::make_unique<OcpQp<NX, NU, N>>(*qp);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, NI, 0, NX, kAllHints>, Generic, N>(*qp, &active);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, NI>, Generic, N>(*q1, &active);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, NI, 0, NX, kIntegratorInputs>, Generic, N>(*q2, &active);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, 0, 0, NX, kZeroS>, Generic, N>(*q3, &active);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, 0, 0, NX, kDiagonalR>, Generic, N>(*q4, &active);
  }
  EXPECT_GT(active, 100);  // the boxes are really active at the optimum
}

TEST(RiccatiIpmStructure, FewerIntegratorRowsThanInputsAndOddSizesGiveTheGenericSolution) {
  // NI < NU (the β block covers only the first NI inputs), and sizes that leave remainders
  // in every register block of the kernels.
  int active = 0;
  for (unsigned seed = 10; seed < 16; ++seed) {
    auto qp = std::make_unique<OcpQp<7, 3, 5>>();
    structured_qp<7, 3, 5, 2>(*qp, seed);
    expect_same_as_generic<RiccatiIpm<7, 3, 5, 2, 0, 7, kAllHints>, RiccatiIpm<7, 3, 5>, 5>(*qp, &active);
    auto q2 = std::make_unique<OcpQp<11, 5, 4>>();
    structured_qp<11, 5, 4, 3>(*q2, seed);
    expect_same_as_generic<RiccatiIpm<11, 5, 4, 3, 0, 11, kAllHints>, RiccatiIpm<11, 5, 4>, 4>(*q2, &active);
  }
  EXPECT_GT(active, 20);
}

TEST(RiccatiIpmStructure, HintsWithGeneralRowsGiveTheGenericSolution) {
  // The NMPC's envelope solver shape: general rows on the wrench (NGX = 6) and the hints.
  constexpr int NX = 19, NU = 6, N = 20, NI = 6, NG = 4;
  int active = 0;
  for (unsigned seed = 30; seed < 32; ++seed) {
    auto qp = std::make_unique<OcpQp<NX, NU, N, NG>>();
    structured_qp<NX, NU, N, NI, NG, 6>(*qp, seed);
    expect_same_as_generic<RiccatiIpm<NX, NU, N, NI, NG, 6, kAllHints>, RiccatiIpm<NX, NU, N, 0, NG>, N>(
        *qp, &active);
  }
  EXPECT_GT(active, 20);
}

TEST(RiccatiIpmStructure, AQpThatBreaksAHintIsRecognised) {
  constexpr int NX = 19, NU = 6, N = 20, NI = 6;
  using Hinted = RiccatiIpm<NX, NU, N, NI, 4, 6, kAllHints>;
  auto good = std::make_unique<OcpQp<NX, NU, N, 4>>();
  structured_qp<NX, NU, N, NI, 4, 6>(*good, 3);
  EXPECT_TRUE(Hinted::satisfies_structure(*good));
  EXPECT_TRUE((RiccatiIpm<NX, NU, N, 0, 4>::satisfies_structure(*good)));
  auto bad = std::make_unique<OcpQp<NX, NU, N, 4>>(*good);
  bad->A[7](2, 10) = 1e-12;  // an integrator row that is not [I 0]
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
  *bad = *good;
  bad->A[0](3, 3) = 1.0 + 1e-15;
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
  *bad = *good;
  bad->B[19](1, 4) = 1e-9;  // an integrator row of B driven by a second input
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
  EXPECT_TRUE((RiccatiIpm<NX, NU, N, NI, 4, 6>::satisfies_structure(*bad)));  // B not hinted
  *bad = *good;
  bad->S[5](0, 12) = 0.1;
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
  *bad = *good;
  bad->R[2](1, 0) = bad->R[2](0, 1) = 0.01;
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
  *bad = *good;
  bad->Dx[20](1, 6) = 0.5;  // a general row that sees a state beyond NGX
  EXPECT_FALSE(Hinted::satisfies_structure(*bad));
}

TEST(RiccatiIpmStructure, HintedSolveDoesNotTouchTheHeap) {
  constexpr int NX = 19, NU = 6, N = 20, NI = 6;
  auto qp = std::make_unique<OcpQp<NX, NU, N>>();
  structured_qp<NX, NU, N, NI>(*qp, 8);
  auto s = std::make_unique<RiccatiIpm<NX, NU, N, NI, 0, 6, kAllHints>>();
  auto sol = std::make_unique<OcpQpSolution<NX, NU, N>>();
  omav::test::HeapGuard g;
  const QpInfo a = s->solve(*qp, *sol, WarmStart::kCold);
  s->prepare(*qp, *sol);
  const QpInfo b = s->solve(*qp, *sol, WarmStart::kPrepared);
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(a.status, QpStatus::kSolved);
  EXPECT_EQ(b.status, QpStatus::kSolved);
}

// The kernels against Eigen's products, for the shapes the solver uses and odd ones.
template <int M, int NC, int K, bool kLower, bool kSub>
void check_gemm(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  constexpr int lda = M + 3, ldc = M + 2;
  Eigen::MatrixXd A(lda, K), B(K, NC), C(ldc, NC);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = U(gen);
  for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = U(gen);
  for (Eigen::Index i = 0; i < C.size(); ++i) C.data()[i] = U(gen);
  const Eigen::MatrixXd ref =
      C.topRows(M) + (kSub ? -1.0 : 1.0) * A.topRows(M) * B;
  // B read as a transposed view of Bt (brs = ld, bcs = 1).
  const Eigen::MatrixXd Bt = B.transpose();
  Eigen::MatrixXd C1 = C;
  kern::gemm<M, NC, K, kLower, kSub>(C1.data(), ldc, A.data(), lda, B.data(), 1, K);
  Eigen::MatrixXd C2 = C;
  kern::gemm<M, NC, K, kLower, kSub>(C2.data(), ldc, A.data(), lda, Bt.data(), NC, 1);
  for (int j = 0; j < NC; ++j)
    for (int i = 0; i < ldc; ++i) {
      if (i >= M) {  // beyond the M rows: untouched
        EXPECT_EQ(C1(i, j), C(i, j));
        continue;
      }
      if (kLower && i < j) continue;  // above the diagonal: unspecified
      EXPECT_NEAR(C1(i, j), ref(i, j), 1e-13) << M << "x" << NC << "x" << K << " " << i << "," << j;
      EXPECT_NEAR(C2(i, j), ref(i, j), 1e-13);
    }
}

TEST(RiccatiIpmStructure, FixedSizeKernelsMatchEigenProducts) {
  check_gemm<19, 25, 13, false, false>(1);
  check_gemm<25, 25, 13, true, false>(2);
  check_gemm<19, 19, 6, true, true>(3);
  check_gemm<6, 6, 6, true, false>(4);
  check_gemm<19, 1, 19, false, false>(5);
  check_gemm<13, 1, 6, false, true>(6);
  check_gemm<1, 3, 2, false, false>(7);
  check_gemm<3, 7, 1, true, true>(8);
  check_gemm<9, 5, 4, false, false>(9);
  check_gemm<17, 9, 11, true, false>(10);
}

}  // namespace
}  // namespace omav::qp
