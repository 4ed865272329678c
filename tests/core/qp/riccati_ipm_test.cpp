#include "core/qp/riccati_ipm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace omav::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Random, feasible OCP-QP whose boxes are active at the optimum for a good share of
// components: a random input sequence inside the input boxes is simulated from x0 and the
// state boxes are placed around that trajectory (so it is feasible), some of them tight.
template <int NX, int NU, int N>
void random_qp(OcpQp<NX, NU, N>& qp, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = U(gen);
    return M;
  };
  qp.set_zero();
  constexpr int NZ = NX + NU;
  qp.x0 = 2.0 * rnd(NX, 1);
  VectorXd x = qp.x0;
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const MatrixXd G = rnd(NZ, NZ);
    const MatrixXd H = G * G.transpose() / NZ + 0.1 * MatrixXd::Identity(NZ, NZ);
    qp.Q[i] = H.bottomRightCorner(NX, NX);
    qp.q[i] = 3.0 * rnd(NX, 1);
    if (k > 0) {
      for (int j = 0; j < NX; ++j) {
        if (j % 2 == 0) {  // every other state component is boxed around the feasible point
          qp.x_lb[i](j) = x(j) - 0.02 - 0.5 * std::abs(U(gen));
          qp.x_ub[i](j) = x(j) + 0.02 + 0.5 * std::abs(U(gen));
        }
      }
    }
    if (k < N) {
      qp.R[i] = H.topLeftCorner(NU, NU);
      qp.S[i] = H.topRightCorner(NU, NX);
      qp.r[i] = 3.0 * rnd(NU, 1);
      qp.A[i] = 0.9 * MatrixXd::Identity(NX, NX) + 0.3 / std::sqrt(NX) * rnd(NX, NX);
      qp.B[i] = rnd(NX, NU);
      qp.b[i] = 0.1 * rnd(NX, 1);
      VectorXd u(NU);
      for (int j = 0; j < NU; ++j) {
        qp.u_lb[i](j) = -0.3 - 0.2 * std::abs(U(gen));
        qp.u_ub[i](j) = 0.3 + 0.2 * std::abs(U(gen));
        u(j) = 0.25 * U(gen);
      }
      x = qp.A[i] * x + qp.B[i] * u + qp.b[i];
    }
  }
}

// The QP in full space, w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N], built independently of
// the solver: min ½wᵀHw + gᵀw s.t. E w = e (dynamics), lb ≤ w ≤ ub.
struct DenseQp {
  MatrixXd H, E;
  VectorXd g, e, lb, ub;
};

template <int NX, int NU, int N>
int u_off(int k) { return k * (NX + NU); }
template <int NX, int NU, int N>
int x_off(int k) { return (k - 1) * (NX + NU) + NU; }  // k >= 1

template <int NX, int NU, int N>
DenseQp dense(const OcpQp<NX, NU, N>& qp) {
  const int n = N * (NX + NU);
  DenseQp d;
  d.H = MatrixXd::Zero(n, n);
  d.g = VectorXd::Zero(n);
  d.E = MatrixXd::Zero(N * NX, n);
  d.e = VectorXd::Zero(N * NX);
  d.lb = VectorXd::Constant(n, -kInf);
  d.ub = VectorXd::Constant(n, kInf);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const int iu = u_off<NX, NU, N>(k);
    d.H.block(iu, iu, NU, NU) = qp.R[i];
    d.g.segment(iu, NU) = qp.r[i];
    d.lb.segment(iu, NU) = qp.u_lb[i];
    d.ub.segment(iu, NU) = qp.u_ub[i];
    if (k == 0) {
      d.g.segment(iu, NU) += qp.S[i] * qp.x0;
    } else {
      const int ix = x_off<NX, NU, N>(k);
      d.H.block(iu, ix, NU, NX) = qp.S[i];
      d.H.block(ix, iu, NX, NU) = qp.S[i].transpose();
    }
    // x_{k+1} − A x_k − B u_k = b_k
    const int row = k * NX;
    d.E.block(row, x_off<NX, NU, N>(k + 1), NX, NX) = MatrixXd::Identity(NX, NX);
    d.E.block(row, iu, NX, NU) = -qp.B[i];
    if (k == 0) d.e.segment(row, NX) = qp.b[i] + qp.A[i] * qp.x0;
    else {
      d.E.block(row, x_off<NX, NU, N>(k), NX, NX) = -qp.A[i];
      d.e.segment(row, NX) = qp.b[i];
    }
  }
  for (int k = 1; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const int ix = x_off<NX, NU, N>(k);
    d.H.block(ix, ix, NX, NX) = qp.Q[i];
    d.g.segment(ix, NX) = qp.q[i];
    d.lb.segment(ix, NX) = qp.x_lb[i];
    d.ub.segment(ix, NX) = qp.x_ub[i];
  }
  return d;
}

template <int NX, int NU, int N>
VectorXd stack_primal(const OcpQpSolution<NX, NU, N>& s) {
  VectorXd w(N * (NX + NU));
  for (int k = 0; k < N; ++k) {
    w.segment(u_off<NX, NU, N>(k), NU) = s.u[static_cast<std::size_t>(k)];
    w.segment(x_off<NX, NU, N>(k + 1), NX) = s.x[static_cast<std::size_t>(k + 1)];
  }
  return w;
}

// Bound multipliers in the dense ordering (λ_l, λ_u ≥ 0 for w ≥ lb, w ≤ ub).
template <int NX, int NU, int N>
void stack_duals(const OcpQpSolution<NX, NU, N>& s, VectorXd& ll, VectorXd& lu) {
  const int n = N * (NX + NU);
  ll.resize(n);
  lu.resize(n);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ll.segment(u_off<NX, NU, N>(k), NU) = s.lam_lb[i].head(NU);
    lu.segment(u_off<NX, NU, N>(k), NU) = s.lam_ub[i].head(NU);
    ll.segment(x_off<NX, NU, N>(k + 1), NX) = s.lam_lb[i + 1].tail(NX);
    lu.segment(x_off<NX, NU, N>(k + 1), NX) = s.lam_ub[i + 1].tail(NX);
  }
}

// Full-space KKT solve with the active set fixed (a different method than Riccati + IPM):
// [H Cᵀ; C 0][w; ν] = [−g; c] with C = [E; active bound rows]. Returns w and ν.
void active_set_solve(const DenseQp& d, const std::vector<int>& act, const VectorXd& act_val,
                      VectorXd& w, VectorXd& nu) {
  const int n = static_cast<int>(d.g.size());
  const int me = static_cast<int>(d.e.size());
  const int ma = static_cast<int>(act.size());
  MatrixXd K = MatrixXd::Zero(n + me + ma, n + me + ma);
  VectorXd rhs = VectorXd::Zero(n + me + ma);
  K.topLeftCorner(n, n) = d.H;
  K.block(0, n, n, me) = d.E.transpose();
  K.block(n, 0, me, n) = d.E;
  rhs.head(n) = -d.g;
  rhs.segment(n, me) = d.e;
  for (int a = 0; a < ma; ++a) {
    K(act[static_cast<std::size_t>(a)], n + me + a) = 1.0;
    K(n + me + a, act[static_cast<std::size_t>(a)]) = 1.0;
    rhs(n + me + a) = act_val(a);
  }
  const VectorXd sol = K.fullPivLu().solve(rhs);
  w = sol.head(n);
  nu = sol.tail(me + ma);
}

template <int NX, int NU, int N>
void check_instance(unsigned seed, int* active_count) {
  auto qp = std::make_unique<OcpQp<NX, NU, N>>();
  random_qp(*qp, seed);
  auto solver = std::make_unique<RiccatiIpm<NX, NU, N>>();
  QpOptions opt;
  opt.tol_stationarity = opt.tol_equality = 1e-10;
  opt.tol_complementarity = 1e-12;
  opt.max_iterations = 60;
  solver->set_options(opt);
  auto sol = std::make_unique<OcpQpSolution<NX, NU, N>>();
  const QpInfo info = solver->solve(*qp, *sol, WarmStart::kCold);
  ASSERT_EQ(info.status, QpStatus::kSolved)
      << "seed " << seed << " it " << info.iterations << " stat " << info.res_stationarity
      << " eq " << info.res_equality << " comp " << info.res_complementarity;
  EXPECT_LE(info.kkt_residual(), 1e-10);

  // KKT conditions recomputed from the dense form.
  const DenseQp d = dense(*qp);
  const VectorXd w = stack_primal(*sol);
  VectorXd ll, lu;
  stack_duals(*sol, ll, lu);
  VectorXd nu_dyn(N * NX);  // dense convention: H w + g + Eᵀν − λ_l + λ_u = 0, ν = −π
  for (int k = 0; k < N; ++k) nu_dyn.segment(k * NX, NX) = -sol->pi[static_cast<std::size_t>(k)];
  const VectorXd stat = d.H * w + d.g + d.E.transpose() * nu_dyn - ll + lu;
  EXPECT_LE(stat.lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
  EXPECT_LE((d.E * w - d.e).lpNorm<Eigen::Infinity>(), 1e-6);
  std::vector<int> act;
  std::vector<double> act_v;
  for (int j = 0; j < w.size(); ++j) {
    EXPECT_GE(ll(j), 0.0);
    EXPECT_GE(lu(j), 0.0);
    if (std::isfinite(d.lb(j))) {
      EXPECT_GE(w(j), d.lb(j) - 1e-6);
      EXPECT_LE(ll(j) * (w(j) - d.lb(j)), 1e-6);
      if (ll(j) > w(j) - d.lb(j)) { act.push_back(j); act_v.push_back(d.lb(j)); }
    }
    if (std::isfinite(d.ub(j))) {
      EXPECT_LE(w(j), d.ub(j) + 1e-6);
      EXPECT_LE(lu(j) * (d.ub(j) - w(j)), 1e-6);
      if (lu(j) > d.ub(j) - w(j)) { act.push_back(j); act_v.push_back(d.ub(j)); }
    }
  }
  *active_count += static_cast<int>(act.size());

  // Independent solve with that active set; it must be optimal in its own right (feasible,
  // multipliers of the right sign) and equal to the IPM solution.
  VectorXd w2, nu2;
  active_set_solve(d, act, Eigen::Map<const VectorXd>(act_v.data(), static_cast<Eigen::Index>(act_v.size())), w2, nu2);
  EXPECT_LE((w2 - w).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
  for (int j = 0; j < w2.size(); ++j) {
    if (std::isfinite(d.lb(j))) { EXPECT_GE(w2(j), d.lb(j) - 1e-9); }
    if (std::isfinite(d.ub(j))) { EXPECT_LE(w2(j), d.ub(j) + 1e-9); }
  }
  for (std::size_t a = 0; a < act.size(); ++a) {
    // +ν on a lower bound row equals −λ_l ≤ 0; on an upper bound row +λ_u ≥ 0.
    const double nua = nu2(N * NX + static_cast<Eigen::Index>(a));
    const bool lower = act_v[a] == d.lb(act[a]);
    if (lower) EXPECT_LE(nua, 1e-9); else EXPECT_GE(nua, -1e-9);
  }
}

TEST(RiccatiIpm, SmallRandomInstancesSatisfyKktAndMatchActiveSetKktSolve) {
  int active = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) check_instance<5, 2, 6>(seed, &active);
  EXPECT_GT(active, 40);  // the instances really exercise the boxes
}

TEST(RiccatiIpm, NmpcSizedRandomInstancesSatisfyKktAndMatchActiveSetKktSolve) {
  int active = 0;
  for (unsigned seed = 100; seed < 105; ++seed) check_instance<19, 6, 20>(seed, &active);
  EXPECT_GT(active, 20);
}

TEST(RiccatiIpm, UnconstrainedProblemIsSolvedInOneNewtonStep) {
  auto qp = std::make_unique<OcpQp<4, 2, 5>>();
  random_qp(*qp, 7);
  for (auto& v : qp->u_lb) v.setConstant(-kInf);
  for (auto& v : qp->u_ub) v.setConstant(kInf);
  for (auto& v : qp->x_lb) v.setConstant(-kInf);
  for (auto& v : qp->x_ub) v.setConstant(kInf);
  RiccatiIpm<4, 2, 5> solver;
  OcpQpSolution<4, 2, 5> sol;
  const QpInfo info = solver.solve(*qp, sol, WarmStart::kCold);
  EXPECT_EQ(info.status, QpStatus::kSolved);
  EXPECT_EQ(info.iterations, 1);  // an LQ problem is one Riccati solve
  const DenseQp d = dense(*qp);
  VectorXd w, nu;
  active_set_solve(d, {}, VectorXd(), w, nu);
  EXPECT_LE((w - stack_primal(sol)).lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(RiccatiIpm, WarmStartFromNeighbouringSolutionTakesFewerIterations) {
  auto qp = std::make_unique<OcpQp<19, 6, 20>>();
  random_qp(*qp, 42);
  QpOptions opt;
  opt.tol_complementarity = 1e-12;
  auto solver = std::make_unique<RiccatiIpm<19, 6, 20>>(opt);
  auto sol = std::make_unique<OcpQpSolution<19, 6, 20>>();
  const QpInfo cold = solver->solve(*qp, *sol, WarmStart::kCold);
  ASSERT_EQ(cold.status, QpStatus::kSolved);
  qp->x0 *= 1.01;  // the next RTI step sees a slightly different initial state
  auto sol_cold = std::make_unique<OcpQpSolution<19, 6, 20>>();
  const QpInfo cold2 = solver->solve(*qp, *sol_cold, WarmStart::kCold);
  const QpInfo warm = solver->solve(*qp, *sol, WarmStart::kPrimalDual);
  ASSERT_EQ(warm.status, QpStatus::kSolved);
  EXPECT_LT(warm.iterations, cold2.iterations);
  for (int k = 0; k < 20; ++k)
    EXPECT_LE((sol->u[static_cast<std::size_t>(k)] - sol_cold->u[static_cast<std::size_t>(k)])
                  .lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(RiccatiIpm, PreparedSolveWithNewInitialStateEqualsAPlainWarmSolve) {
  // prepare() does the x0-independent part (initialisation, first factorisation); solving
  // after only x0 changed must give exactly what a plain warm-started solve gives.
  auto qp = std::make_unique<OcpQp<19, 6, 20>>();
  random_qp(*qp, 77);
  auto solver = std::make_unique<RiccatiIpm<19, 6, 20>>();
  auto a = std::make_unique<OcpQpSolution<19, 6, 20>>();
  ASSERT_EQ(solver->solve(*qp, *a, WarmStart::kCold).status, QpStatus::kSolved);
  auto b = std::make_unique<OcpQpSolution<19, 6, 20>>(*a);
  solver->prepare(*qp, *b);
  qp->x0 *= 0.98;
  const QpInfo ia = solver->solve(*qp, *a, WarmStart::kPrimalDual);
  const QpInfo ib = solver->solve(*qp, *b, WarmStart::kPrepared);
  ASSERT_EQ(ia.status, QpStatus::kSolved);
  ASSERT_EQ(ib.status, QpStatus::kSolved);
  EXPECT_EQ(ia.iterations, ib.iterations);
  for (int k = 0; k < 20; ++k)
    EXPECT_LE((a->u[static_cast<std::size_t>(k)] - b->u[static_cast<std::size_t>(k)])
                  .lpNorm<Eigen::Infinity>(), 1e-12);
}

// Scripted clock for the deadline: the n-th reading returns t[n] (µs).
struct ScriptedClock {
  const double* t;
  int n{0};
};
double scripted_now(void* ctx) noexcept {
  auto* c = static_cast<ScriptedClock*>(ctx);
  return c->t[c->n++];
}

TEST(RiccatiIpm, DeadlineCountsAFullIterationAfterTheCheapPreparedOneAndStopsInTime) {
  // A cold solve whose iterations take 100 µs each teaches the solver what a full iteration
  // (with its factorisation) costs. A prepared solve whose first iteration took only 20 µs
  // (prepare() did the factorisation) must then not start a second one under a 110 µs budget:
  // 20 + 100 > 110. Estimating from the 20 µs alone (20 + 20 < 110) would start it and end
  // at 120 µs, past the budget.
  auto qp = std::make_unique<OcpQp<19, 6, 20>>();
  random_qp(*qp, 91);
  auto solver = std::make_unique<RiccatiIpm<19, 6, 20>>();
  auto sol = std::make_unique<OcpQpSolution<19, 6, 20>>();
  double ramp[64];
  for (int i = 0; i < 64; ++i) ramp[i] = 100.0 * i;
  ScriptedClock c1{ramp};
  QpDeadline d1{&scripted_now, &c1, 450.0};  // stops before the 5th iteration (400 + 100 > 450)
  const QpInfo i1 = solver->solve(*qp, *sol, WarmStart::kCold, d1);
  ASSERT_EQ(i1.status, QpStatus::kDeadline);
  EXPECT_EQ(i1.iterations, 4);
  EXPECT_TRUE(i1.early_exit);
  solver->prepare(*qp, *sol);
  const double t2[] = {0.0, 20.0, 120.0, 220.0, 320.0};
  ScriptedClock c2{t2};
  QpDeadline d2{&scripted_now, &c2, 110.0};
  const QpInfo i2 = solver->solve(*qp, *sol, WarmStart::kPrepared, d2);
  ASSERT_EQ(i2.status, QpStatus::kDeadline);
  EXPECT_EQ(i2.iterations, 1);
  EXPECT_LE(t2[c2.n - 1], 110.0);  // the last clock reading: the solve ended inside its budget
}

TEST(RiccatiIpm, IntegratorRowStructureHintGivesTheDenseSolution) {
  // A_k = [I 0; A_b] in its first 2 rows: the structured Riccati products must give the
  // same iterates as the dense ones.
  auto qp = std::make_unique<OcpQp<5, 2, 6>>();
  random_qp(*qp, 31);
  for (auto& A : qp->A) {
    A.topRows<2>().setZero();
    A.topLeftCorner<2, 2>().setIdentity();
  }
  RiccatiIpm<5, 2, 6> dense;
  RiccatiIpm<5, 2, 6, 2> structured;
  OcpQpSolution<5, 2, 6> a, b;
  const QpInfo ia = dense.solve(*qp, a, WarmStart::kCold);
  const QpInfo ib = structured.solve(*qp, b, WarmStart::kCold);
  ASSERT_EQ(ia.status, QpStatus::kSolved);
  EXPECT_EQ(ia.iterations, ib.iterations);
  for (int k = 0; k < 6; ++k)
    EXPECT_LE((a.u[static_cast<std::size_t>(k)] - b.u[static_cast<std::size_t>(k)]).norm(), 1e-10);
}

TEST(RiccatiIpm, InfeasibleBoxesAreReportedNotNaN) {
  auto qp = std::make_unique<OcpQp<4, 2, 5>>();
  random_qp(*qp, 3);
  qp->u_lb[2].setConstant(1.0);  // lb > ub: no solution
  qp->u_ub[2].setConstant(-1.0);
  RiccatiIpm<4, 2, 5> solver;
  OcpQpSolution<4, 2, 5> sol;
  const QpInfo info = solver.solve(*qp, sol, WarmStart::kCold);
  EXPECT_NE(info.status, QpStatus::kSolved);
}

TEST(RiccatiIpm, SolveDoesNotTouchTheHeap) {
  auto qp = std::make_unique<OcpQp<19, 6, 20>>();
  random_qp(*qp, 9);
  auto solver = std::make_unique<RiccatiIpm<19, 6, 20>>();
  auto sol = std::make_unique<OcpQpSolution<19, 6, 20>>();
  omav::test::HeapGuard g;
  const QpInfo a = solver->solve(*qp, *sol, WarmStart::kCold);
  const QpInfo b = solver->solve(*qp, *sol, WarmStart::kPrimalDual);
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(a.status, QpStatus::kSolved);
  EXPECT_EQ(b.status, QpStatus::kSolved);
}

}  // namespace
}  // namespace omav::qp
