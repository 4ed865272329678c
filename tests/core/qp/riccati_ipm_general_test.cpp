// The Riccati IPM with NG general stage rows d_lb ≤ Dx_k x_k + Du_k u_k ≤ d_ub, checked against
// an independent full-space solve: the KKT conditions rebuilt from the dense problem and an
// equality-constrained KKT solve with the IPM's active set (a different method), on random
// instances whose general rows are active at the optimum.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <random>
#include <vector>

#include "core/qp/riccati_ipm.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

template <int NX, int NU, int N, int NG>
void random_qp(OcpQp<NX, NU, N, NG>& qp, unsigned seed, bool boxes) {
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
    VectorXd u = VectorXd::Zero(NU);
    if (k < N) {
      qp.R[i] = H.topLeftCorner(NU, NU);
      qp.S[i] = H.topRightCorner(NU, NX);
      qp.r[i] = 3.0 * rnd(NU, 1);
      qp.A[i] = 0.9 * MatrixXd::Identity(NX, NX) + 0.3 / std::sqrt(NX) * rnd(NX, NX);
      qp.B[i] = rnd(NX, NU);
      qp.b[i] = 0.1 * rnd(NX, 1);
      for (int j = 0; j < NU; ++j) {
        u(j) = 0.25 * U(gen);
        if (boxes && j % 2 == 0) {
          qp.u_lb[i](j) = -0.3 - 0.2 * std::abs(U(gen));
          qp.u_ub[i](j) = 0.3 + 0.2 * std::abs(U(gen));
        }
      }
    }
    if (boxes && k > 0) {
      for (int j = 0; j < NX; j += 3) {
        qp.x_lb[i](j) = x(j) - 0.05 - 0.5 * std::abs(U(gen));
        qp.x_ub[i](j) = x(j) + 0.05 + 0.5 * std::abs(U(gen));
      }
    }
    // General rows around the feasible trajectory (x, u); at k = 0 only through u_0, at
    // k = N only through x_N.
    qp.Dx[i] = rnd(NG, NX);
    if (k == 0) qp.Dx[i].setZero();
    if (k < N) qp.Du[i] = rnd(NG, NU);
    const VectorXd g = qp.Dx[i] * x + (k < N ? MatrixXd(qp.Du[i] * u) : VectorXd::Zero(NG));
    for (int j = 0; j < NG; ++j) {
      if (k == 0 && k < N && j == NG - 1) continue;  // one row left unbounded (masked)
      qp.d_lb[i](j) = g(j) - 0.02 - 0.3 * std::abs(U(gen));
      if (j % 3 != 2) qp.d_ub[i](j) = g(j) + 0.02 + 0.3 * std::abs(U(gen));  // some one-sided
    }
    if (k < N) x = qp.A[i] * x + qp.B[i] * u + qp.b[i];
  }
}

// Dense form on w = [u_0, x_1, u_1, ..., u_{N-1}, x_N]: min ½wᵀHw + gᵀw, E w = e,
// lb ≤ w ≤ ub, c_lb ≤ C w ≤ c_ub (general rows, Dx_0 x̂_0 moved to the bounds).
struct DenseQp {
  MatrixXd H, E, C;
  VectorXd g, e, lb, ub, c_lb, c_ub;
};

template <int NX, int NU>
int u_off(int k) { return k * (NX + NU); }
template <int NX, int NU>
int x_off(int k) { return (k - 1) * (NX + NU) + NU; }

template <int NX, int NU, int N, int NG>
DenseQp dense(const OcpQp<NX, NU, N, NG>& qp) {
  const int n = N * (NX + NU);
  DenseQp d;
  d.H = MatrixXd::Zero(n, n);
  d.g = VectorXd::Zero(n);
  d.E = MatrixXd::Zero(N * NX, n);
  d.e = VectorXd::Zero(N * NX);
  d.lb = VectorXd::Constant(n, -kInf);
  d.ub = VectorXd::Constant(n, kInf);
  d.C = MatrixXd::Zero((N + 1) * NG, n);
  d.c_lb = VectorXd::Constant((N + 1) * NG, -kInf);
  d.c_ub = VectorXd::Constant((N + 1) * NG, kInf);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const int iu = u_off<NX, NU>(k);
    d.H.block(iu, iu, NU, NU) = qp.R[i];
    d.g.segment(iu, NU) = qp.r[i];
    d.lb.segment(iu, NU) = qp.u_lb[i];
    d.ub.segment(iu, NU) = qp.u_ub[i];
    d.C.block(k * NG, iu, NG, NU) = qp.Du[i];
    if (k == 0) {
      d.g.segment(iu, NU) += qp.S[i] * qp.x0;
    } else {
      const int ix = x_off<NX, NU>(k);
      d.H.block(iu, ix, NU, NX) = qp.S[i];
      d.H.block(ix, iu, NX, NU) = qp.S[i].transpose();
    }
    const int row = k * NX;
    d.E.block(row, x_off<NX, NU>(k + 1), NX, NX) = MatrixXd::Identity(NX, NX);
    d.E.block(row, iu, NX, NU) = -qp.B[i];
    if (k == 0) {
      d.e.segment(row, NX) = qp.b[i] + qp.A[i] * qp.x0;
    } else {
      d.E.block(row, x_off<NX, NU>(k), NX, NX) = -qp.A[i];
      d.e.segment(row, NX) = qp.b[i];
    }
  }
  for (int k = 0; k <= N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    VectorXd c0 = VectorXd::Zero(NG);
    if (k == 0) c0 = qp.Dx[i] * qp.x0;
    else d.C.block(k * NG, x_off<NX, NU>(k), NG, NX) = qp.Dx[i];
    d.c_lb.segment(k * NG, NG) = qp.d_lb[i] - c0;
    d.c_ub.segment(k * NG, NG) = qp.d_ub[i] - c0;
    if (k == 0) continue;
    const int ix = x_off<NX, NU>(k);
    d.H.block(ix, ix, NX, NX) = qp.Q[i];
    d.g.segment(ix, NX) = qp.q[i];
    d.lb.segment(ix, NX) = qp.x_lb[i];
    d.ub.segment(ix, NX) = qp.x_ub[i];
  }
  return d;
}

template <int NX, int NU, int N, int NG>
VectorXd stack_primal(const OcpQpSolution<NX, NU, N, NG>& s) {
  VectorXd w(N * (NX + NU));
  for (int k = 0; k < N; ++k) {
    w.segment(u_off<NX, NU>(k), NU) = s.u[static_cast<std::size_t>(k)];
    w.segment(x_off<NX, NU>(k + 1), NX) = s.x[static_cast<std::size_t>(k + 1)];
  }
  return w;
}

// Equality-constrained KKT solve with a fixed active set: rows of C and of the identity.
VectorXd active_set_solve(const DenseQp& d, const MatrixXd& Cact, const VectorXd& cval,
                          VectorXd& nu) {
  const int n = static_cast<int>(d.g.size());
  const int me = static_cast<int>(d.e.size());
  const int ma = static_cast<int>(Cact.rows());
  MatrixXd K = MatrixXd::Zero(n + me + ma, n + me + ma);
  VectorXd rhs = VectorXd::Zero(n + me + ma);
  K.topLeftCorner(n, n) = d.H;
  K.block(0, n, n, me) = d.E.transpose();
  K.block(n, 0, me, n) = d.E;
  if (ma > 0) {
    K.block(0, n + me, n, ma) = Cact.transpose();
    K.block(n + me, 0, ma, n) = Cact;
    rhs.tail(ma) = cval;
  }
  rhs.head(n) = -d.g;
  rhs.segment(n, me) = d.e;
  const VectorXd sol = K.fullPivLu().solve(rhs);
  nu = sol.tail(ma);
  return sol.head(n);
}

template <int NX, int NU, int N, int NG>
void check_instance(unsigned seed, bool boxes, int* general_active) {
  auto qp = std::make_unique<OcpQp<NX, NU, N, NG>>();
  random_qp(*qp, seed, boxes);
  QpOptions opt;
  opt.tol_stationarity = opt.tol_equality = 1e-10;
  opt.tol_complementarity = 1e-12;
  opt.max_iterations = 80;
  auto solver = std::make_unique<RiccatiIpm<NX, NU, N, 0, NG>>(opt);
  auto sol = std::make_unique<OcpQpSolution<NX, NU, N, NG>>();
  const QpInfo info = solver->solve(*qp, *sol, WarmStart::kCold);
  ASSERT_EQ(info.status, QpStatus::kSolved)
      << "seed " << seed << " it " << info.iterations << " stat " << info.res_stationarity
      << " eq " << info.res_equality << " comp " << info.res_complementarity;

  const DenseQp d = dense(*qp);
  const VectorXd w = stack_primal(*sol);
  const int n = static_cast<int>(w.size());
  // Multipliers in the dense ordering.
  VectorXd ll(n), lu(n), gl((N + 1) * NG), gu((N + 1) * NG), nu_dyn(N * NX);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ll.segment(u_off<NX, NU>(k), NU) = sol->lam_lb[i].head(NU);
    lu.segment(u_off<NX, NU>(k), NU) = sol->lam_ub[i].head(NU);
    ll.segment(x_off<NX, NU>(k + 1), NX) = sol->lam_lb[i + 1].tail(NX);
    lu.segment(x_off<NX, NU>(k + 1), NX) = sol->lam_ub[i + 1].tail(NX);
    nu_dyn.segment(k * NX, NX) = -sol->pi[i];
  }
  for (int k = 0; k <= N; ++k) {
    gl.segment(k * NG, NG) = sol->lam_glb[static_cast<std::size_t>(k)];
    gu.segment(k * NG, NG) = sol->lam_gub[static_cast<std::size_t>(k)];
  }
  const VectorXd stat =
      d.H * w + d.g + d.E.transpose() * nu_dyn - ll + lu + d.C.transpose() * (gu - gl);
  EXPECT_LE(stat.lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
  EXPECT_LE((d.E * w - d.e).lpNorm<Eigen::Infinity>(), 1e-6);
  const VectorXd c = d.C * w;
  std::vector<Eigen::Index> rows_c, rows_b;
  std::vector<double> val_c, val_b;
  for (Eigen::Index j = 0; j < c.size(); ++j) {
    EXPECT_GE(gl(j), 0.0);
    EXPECT_GE(gu(j), 0.0);
    if (std::isfinite(d.c_lb(j))) {
      EXPECT_GE(c(j), d.c_lb(j) - 1e-7) << "seed " << seed << " row " << j;
      EXPECT_LE(gl(j) * (c(j) - d.c_lb(j)), 1e-6);
      if (gl(j) > c(j) - d.c_lb(j)) { rows_c.push_back(j); val_c.push_back(d.c_lb(j)); }
    } else {
      EXPECT_EQ(gl(j), 0.0);  // an infinite bound carries no multiplier
    }
    if (std::isfinite(d.c_ub(j))) {
      EXPECT_LE(c(j), d.c_ub(j) + 1e-7) << "seed " << seed << " row " << j;
      EXPECT_LE(gu(j) * (d.c_ub(j) - c(j)), 1e-6);
      if (gu(j) > d.c_ub(j) - c(j)) { rows_c.push_back(j); val_c.push_back(d.c_ub(j)); }
    } else {
      EXPECT_EQ(gu(j), 0.0);
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isfinite(d.lb(j))) {
      EXPECT_GE(w(j), d.lb(j) - 1e-7);
      if (ll(j) > w(j) - d.lb(j)) { rows_b.push_back(j); val_b.push_back(d.lb(j)); }
    }
    if (std::isfinite(d.ub(j))) {
      EXPECT_LE(w(j), d.ub(j) + 1e-7);
      if (lu(j) > d.ub(j) - w(j)) { rows_b.push_back(j); val_b.push_back(d.ub(j)); }
    }
  }
  *general_active += static_cast<int>(rows_c.size());
  const auto na = static_cast<Eigen::Index>(rows_c.size() + rows_b.size());
  MatrixXd Cact = MatrixXd::Zero(na, n);
  VectorXd cval(na);
  Eigen::Index a = 0;
  for (std::size_t r = 0; r < rows_c.size(); ++r, ++a) {
    Cact.row(a) = d.C.row(rows_c[r]);
    cval(a) = val_c[r];
  }
  for (std::size_t r = 0; r < rows_b.size(); ++r, ++a) {
    Cact(a, rows_b[r]) = 1.0;
    cval(a) = val_b[r];
  }
  VectorXd nu;
  const VectorXd w2 = active_set_solve(d, Cact, cval, nu);
  EXPECT_LE((w2 - w).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
  // The independent solution is optimal in its own right: feasible for every row, with
  // multipliers of the right sign on its active rows.
  const VectorXd c2 = d.C * w2;
  for (Eigen::Index j = 0; j < c2.size(); ++j) {
    if (std::isfinite(d.c_lb(j))) { EXPECT_GE(c2(j), d.c_lb(j) - 1e-9); }
    if (std::isfinite(d.c_ub(j))) { EXPECT_LE(c2(j), d.c_ub(j) + 1e-9); }
  }
  a = 0;
  for (std::size_t r = 0; r < rows_c.size(); ++r, ++a) {
    const bool lower = val_c[r] == d.c_lb(rows_c[r]);
    if (lower) { EXPECT_LE(nu(a), 1e-9); } else { EXPECT_GE(nu(a), -1e-9); }
  }
}

TEST(RiccatiIpmGeneral, SmallRandomInstancesWithActiveGeneralRowsMatchAnActiveSetKktSolve) {
  int active = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) check_instance<5, 2, 6, 3>(seed, false, &active);
  EXPECT_GT(active, 40);  // the general rows really bind
}

TEST(RiccatiIpmGeneral, GeneralRowsTogetherWithBoxesMatchAnActiveSetKktSolve) {
  int active = 0;
  for (unsigned seed = 21; seed <= 40; ++seed) check_instance<5, 2, 6, 3>(seed, true, &active);
  EXPECT_GT(active, 30);
}

TEST(RiccatiIpmGeneral, NmpcSizedInstancesMatchAnActiveSetKktSolve) {
  int active = 0;
  for (unsigned seed = 100; seed < 103; ++seed) check_instance<19, 6, 20, 12>(seed, true, &active);
  EXPECT_GT(active, 20);
}

TEST(RiccatiIpmGeneral, UnboundedGeneralRowsGiveTheBoxOnlySolverExactly) {
  // NG rows with both bounds infinite (masked) must not change a single iterate: the same
  // iteration count and the same primal as the NG = 0 solver on the same box problem.
  auto qp = std::make_unique<OcpQp<19, 6, 20, 4>>();
  random_qp(*qp, 55, true);
  auto box = std::make_unique<OcpQp<19, 6, 20>>();
  box->set_zero();
  for (std::size_t i = 0; i <= 20; ++i) {
    qp->d_lb[i].setConstant(-kInf);
    qp->d_ub[i].setConstant(kInf);
    box->Q[i] = qp->Q[i]; box->q[i] = qp->q[i]; box->x_lb[i] = qp->x_lb[i]; box->x_ub[i] = qp->x_ub[i];
    if (i < 20) {
      box->A[i] = qp->A[i]; box->B[i] = qp->B[i]; box->b[i] = qp->b[i]; box->R[i] = qp->R[i];
      box->S[i] = qp->S[i]; box->r[i] = qp->r[i]; box->u_lb[i] = qp->u_lb[i]; box->u_ub[i] = qp->u_ub[i];
    }
  }
  box->x0 = qp->x0;
  auto s_g = std::make_unique<RiccatiIpm<19, 6, 20, 0, 4>>();
  auto s_b = std::make_unique<RiccatiIpm<19, 6, 20>>();
  auto a = std::make_unique<OcpQpSolution<19, 6, 20, 4>>();
  auto b = std::make_unique<OcpQpSolution<19, 6, 20>>();
  const QpInfo ia = s_g->solve(*qp, *a, WarmStart::kCold);
  const QpInfo ib = s_b->solve(*box, *b, WarmStart::kCold);
  ASSERT_EQ(ib.status, QpStatus::kSolved);
  EXPECT_EQ(ia.status, ib.status);
  EXPECT_EQ(ia.iterations, ib.iterations);
  for (std::size_t k = 0; k < 20; ++k) EXPECT_LE((a->u[k] - b->u[k]).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(RiccatiIpmGeneral, LeadingColumnHintGivesTheFullSolution) {
  // Dx_k zero beyond its first 3 columns: the structured products (NGX = 3) must give the
  // same iterates as the full ones.
  auto qp = std::make_unique<OcpQp<19, 6, 20, 12>>();
  random_qp(*qp, 61, true);
  for (auto& D : qp->Dx) D.rightCols<16>().setZero();
  for (std::size_t k = 1; k <= 20; ++k) {  // re-centre the bounds on the trajectory's rows
    qp->d_lb[k].setConstant(-kInf);
    qp->d_ub[k].setConstant(kInf);
  }
  auto full = std::make_unique<RiccatiIpm<19, 6, 20, 0, 12>>();
  auto hint = std::make_unique<RiccatiIpm<19, 6, 20, 0, 12, 3>>();
  auto a = std::make_unique<OcpQpSolution<19, 6, 20, 12>>();
  auto b = std::make_unique<OcpQpSolution<19, 6, 20, 12>>();
  ASSERT_EQ(full->solve(*qp, *a, WarmStart::kCold).status, QpStatus::kSolved);
  // Bound the rows around the solution so that some are active, then solve both again.
  for (std::size_t k = 1; k <= 20; ++k) {
    const Eigen::Matrix<double, 12, 1> g = qp->Dx[k] * a->x[k] + (k < 20 ? (qp->Du[k] * a->u[k]).eval() : Eigen::Matrix<double, 12, 1>::Zero().eval());
    qp->d_lb[k] = g.array() - 0.05;
    qp->d_ub[k] = g.array() + 0.01 * static_cast<double>(k % 3);
  }
  const QpInfo ia = full->solve(*qp, *a, WarmStart::kCold);
  const QpInfo ib = hint->solve(*qp, *b, WarmStart::kCold);
  ASSERT_EQ(ia.status, QpStatus::kSolved);
  EXPECT_EQ(ia.iterations, ib.iterations);
  double lam = 0.0;
  for (std::size_t k = 0; k <= 20; ++k) lam = std::max(lam, a->lam_gub[k].maxCoeff());
  EXPECT_GT(lam, 1e-3);  // some rows are active
  for (std::size_t k = 0; k < 20; ++k) EXPECT_LE((a->u[k] - b->u[k]).lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(RiccatiIpmGeneral, PreparedAndWarmSolvesWithGeneralRowsStayCorrectAndHeapFree) {
  auto qp = std::make_unique<OcpQp<19, 6, 20, 12>>();
  random_qp(*qp, 7, true);
  QpOptions opt;
  opt.max_iterations = 60;
  auto solver = std::make_unique<RiccatiIpm<19, 6, 20, 0, 12>>(opt);
  auto a = std::make_unique<OcpQpSolution<19, 6, 20, 12>>();
  auto b = std::make_unique<OcpQpSolution<19, 6, 20, 12>>();
  ASSERT_EQ(solver->solve(*qp, *a, WarmStart::kCold).status, QpStatus::kSolved);
  *b = *a;
  qp->x0 *= 0.98;
  omav::test::HeapGuard g;
  const QpInfo ia = solver->solve(*qp, *a, WarmStart::kPrimalDual);
  solver->prepare(*qp, *b);
  const QpInfo ib = solver->solve(*qp, *b, WarmStart::kPrepared);
  EXPECT_EQ(g.count(), 0u);
  ASSERT_EQ(ia.status, QpStatus::kSolved);
  ASSERT_EQ(ib.status, QpStatus::kSolved);
  EXPECT_EQ(ia.iterations, ib.iterations);
  auto c = std::make_unique<OcpQpSolution<19, 6, 20, 12>>();
  ASSERT_EQ(solver->solve(*qp, *c, WarmStart::kCold).status, QpStatus::kSolved);
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_LE((a->u[k] - b->u[k]).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LE((a->u[k] - c->u[k]).lpNorm<Eigen::Infinity>(), 1e-5);
  }
}

TEST(RiccatiIpmGeneral, EarlyExitReportsTheGeneralRowViolation) {
  auto qp = std::make_unique<OcpQp<5, 2, 6, 3>>();
  random_qp(*qp, 3, false);
  QpOptions opt;
  opt.max_iterations = 1;  // stop after one interior-point step from the cold start
  RiccatiIpm<5, 2, 6, 0, 3> solver(opt);
  OcpQpSolution<5, 2, 6, 3> sol;
  const QpInfo info = solver.solve(*qp, sol, WarmStart::kCold);
  ASSERT_EQ(info.status, QpStatus::kMaxIterations);
  // Recompute the violation independently from the primal.
  double v = 0.0;
  for (std::size_t k = 0; k <= 6; ++k) {
    Eigen::Matrix<double, 3, 1> g = qp->Dx[k] * sol.x[k];
    if (k < 6) g += qp->Du[k] * sol.u[k];
    for (int j = 0; j < 3; ++j) {
      if (std::isfinite(qp->d_lb[k](j))) v = std::max(v, qp->d_lb[k](j) - g(j));
      if (std::isfinite(qp->d_ub[k](j))) v = std::max(v, g(j) - qp->d_ub[k](j));
    }
  }
  EXPECT_NEAR(info.general_violation, v, 1e-12);
}

}  // namespace
}  // namespace omav::qp
