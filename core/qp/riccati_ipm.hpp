#pragma once
// Primal-dual interior-point solver for the box-constrained OCP-QP of core/qp/ocp_qp.hpp.
// Method (learned from Frison & Diehl, "HPIPM: a high-performance quadratic programming
// framework for model predictive control", IFAC 2020, and Rao, Wright & Rawlings,
// "Application of interior-point methods to MPC", JOTA 1998):
//  * Mehrotra predictor-corrector on the KKT conditions of the QP, one step length;
//  * the slacks and multipliers of the boxes are eliminated, leaving a diagonal barrier
//    Hessian D = λ_l/s_l + λ_u/s_u on each stage; the remaining equality-constrained LQ
//    problem is solved by a backward Riccati recursion (factorisation once per iteration,
//    reused by predictor and corrector) and a forward substitution, O(N·(NX+NU)³);
//  * x_0 is fixed and eliminated (dx_0 = 0);
//  * NG general rows per stage, d_lb ≤ D_k z_k ≤ d_ub with D_k = [Du_k Dx_k] on z_k = [u_k; x_k]
//    (template parameter, default 0): their slacks and multipliers are eliminated the same
//    way, adding D_kᵀ Σ_k D_k (Σ = λ_l/s_l + λ_u/s_u per row) to the stage blocks R, S, Q and
//    D_kᵀ(...) to the modified gradient. With NG = 0 all of it is `if constexpr`'d away: the
//    box-only solver is compiled exactly as before.
// Everything is fixed-size: the solver object holds all workspace, solve() never allocates.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "core/qp/ocp_qp.hpp"

namespace omav::qp {

enum class WarmStart : std::uint8_t {
  kCold,        // start from zero primal, unit slacks/multipliers
  kPrimalDual,  // start from `sol` (x, u, π, λ); slacks recomputed from the primal
  kPrepared,    // continue from prepare(): initialisation and first factorisation done
};

/// NI (optional structure hint): the first NI rows of every A_k are [I 0] (states that are
/// pure integrators of the input, such as the NMPC's wrench states); the Riccati products with
/// A then skip them (≈20 % fewer flops for the NMPC). The solver relies on it: pass 0 unless
/// it holds exactly.
/// NG: general rows per stage (ocp_qp.hpp). NGX (structure hint): every Dx_k is zero beyond
/// its first NGX columns (the NMPC's envelope rows see only the wrench, 6 of 19 states); the
/// barrier products Dxᵀ Σ Dx then touch only that block. The solver relies on it as on NI.
template <int NX, int NU, int N, int NI = 0, int NG = 0, int NGX = NX>
class RiccatiIpm {
 public:
  static_assert(NI >= 0 && NI < NX, "NI leading integrator rows must leave a dense block");
  static_assert(NG >= 0, "NG general rows per stage");
  static_assert(NGX > 0 && NGX <= NX, "NGX leading state columns of Dx");
  static constexpr int NZ = NX + NU;
  static constexpr int NR = NX - NI;  // rows of A that are dense
  using Qp = OcpQp<NX, NU, N, NG>;
  using Solution = OcpQpSolution<NX, NU, N, NG>;
  using MatXX = typename Qp::MatXX;
  using MatXU = typename Qp::MatXU;
  using MatUX = typename Qp::MatUX;
  using MatUU = typename Qp::MatUU;
  using VecX = typename Qp::VecX;
  using VecU = typename Qp::VecU;
  using VecZ = Eigen::Matrix<double, NZ, 1>;
  using VecG = Eigen::Matrix<double, NG, 1>;

  explicit RiccatiIpm(const QpOptions& opt = {}) noexcept : opt_(opt) {}
  void set_options(const QpOptions& opt) noexcept { opt_ = opt; }
  const QpOptions& options() const noexcept { return opt_; }

  /// Solve `qp`, writing the iterate to `sol`. Real-time safe: noexcept, no allocation, no
  /// blocking; cost bounded by options().max_iterations Riccati factorisations.
  /// With `deadline` active the solve also ends early when the budget would be exceeded
  /// (status kDeadline); on either early exit the primal is projected onto the boxes.
  QpInfo solve(const Qp& qp, Solution& sol, WarmStart ws,
               const QpDeadline& deadline = QpDeadline{}) noexcept {
    QpInfo info;
    const bool timed = deadline.active();
    const double t_start = timed ? deadline.now_us(deadline.ctx) : 0.0;
    double t_last = t_start, t_iter_max = 0.0;
    const bool pre = ws == WarmStart::kPrepared && prepared_;
    prepared_ = false;
    if (!pre) {
      init_bounds(qp);
      initialise(qp, sol, ws != WarmStart::kCold && sol.valid);
    }
    sol.x[0] = qp.x0;
    for (int it = 0;; ++it) {
      const double mu = residuals(qp, sol, info);
      info.iterations = it;
      if (!std::isfinite(mu) || !std::isfinite(info.res_stationarity) ||
          !std::isfinite(info.res_equality)) {
        info.status = QpStatus::kNumericalFailure;
        sol.valid = false;
        return info;
      }
      if (info.res_stationarity <= opt_.tol_stationarity && info.res_equality <= opt_.tol_equality &&
          info.res_complementarity <= opt_.tol_complementarity) {
        info.status = QpStatus::kSolved;
        sol.valid = true;
        return info;
      }
      if (timed && it > 0) {
        const double t = deadline.now_us(deadline.ctx);
        const double d = t - t_last;
        t_iter_max = std::fmax(t_iter_max, d);
        // Iteration it−1 factorised unless it was the prepared first one: remember the cost
        // of a full iteration across solves (slowly decaying maximum), because the next
        // iteration is always a full one and the prepared first is much cheaper.
        if (!(pre && it == 1)) full_iter_us_ = std::fmax(d, 0.99 * full_iter_us_);
        t_last = t;
      }
      if (it >= opt_.max_iterations ||
          (timed && it > 0 &&
           t_last - t_start + std::fmax(t_iter_max, full_iter_us_) > deadline.budget_us)) {
        info.status = it >= opt_.max_iterations ? QpStatus::kMaxIterations : QpStatus::kDeadline;
        info.early_exit = true;
        project_primal(sol);
        if constexpr (NG > 0) info.general_violation = general_violation(qp, sol);
        sol.valid = true;
        return info;
      }
      if (!(pre && it == 0) && !factorise(qp, sol)) {
        info.status = QpStatus::kNumericalFailure;
        sol.valid = false;
        return info;
      }
      // Predictor (affine scaling): target s·λ = 0.
      for (int k = 0; k <= N; ++k) {
        const auto i = idx(k);
        rc_l_[i] = sol.s_lb[i].cwiseProduct(sol.lam_lb[i]);
        rc_u_[i] = sol.s_ub[i].cwiseProduct(sol.lam_ub[i]);
        if constexpr (NG > 0) {
          rcg_l_[i] = sol.s_glb[i].cwiseProduct(sol.lam_glb[i]);
          rcg_u_[i] = sol.s_gub[i].cwiseProduct(sol.lam_gub[i]);
        }
      }
      newton_direction(qp, sol);
      const double a_aff = std::fmin(1.0, max_step(sol));
      double mu_aff = 0.0;
      for (int k = 0; k <= N; ++k) {
        const auto i = idx(k);
        mu_aff += (sol.s_lb[i] + a_aff * ds_l_[i]).dot(sol.lam_lb[i] + a_aff * dl_l_[i]);
        mu_aff += (sol.s_ub[i] + a_aff * ds_u_[i]).dot(sol.lam_ub[i] + a_aff * dl_u_[i]);
        if constexpr (NG > 0) {
          mu_aff += (sol.s_glb[i] + a_aff * dsg_l_[i]).dot(sol.lam_glb[i] + a_aff * dlg_l_[i]);
          mu_aff += (sol.s_gub[i] + a_aff * dsg_u_[i]).dot(sol.lam_gub[i] + a_aff * dlg_u_[i]);
        }
      }
      mu_aff = n_bounds_ > 0 ? mu_aff / n_bounds_ : 0.0;
      const double ratio = mu > 0.0 ? mu_aff / mu : 0.0;
      // Centring target σμ, σ = (μ_aff/μ)³ (Mehrotra); floored at a tenth of the
      // complementarity tolerance so that s·λ is not driven far below what is asked for,
      // which would make D = λ/s needlessly ill-conditioned.
      const double sigma_mu = std::fmax(ratio * ratio * ratio * mu, 0.1 * opt_.tol_complementarity);
      // Corrector: s·λ + Δs_aff·Δλ_aff − σμ (masked components stay zero).
      for (int k = 0; k <= N; ++k) {
        const auto i = idx(k);
        rc_l_[i] += (ds_l_[i].cwiseProduct(dl_l_[i]) - sigma_mu * m_l_[i]).cwiseProduct(m_l_[i]);
        rc_u_[i] += (ds_u_[i].cwiseProduct(dl_u_[i]) - sigma_mu * m_u_[i]).cwiseProduct(m_u_[i]);
        if constexpr (NG > 0) {
          rcg_l_[i] += (dsg_l_[i].cwiseProduct(dlg_l_[i]) - sigma_mu * mg_l_[i]).cwiseProduct(mg_l_[i]);
          rcg_u_[i] += (dsg_u_[i].cwiseProduct(dlg_u_[i]) - sigma_mu * mg_u_[i]).cwiseProduct(mg_u_[i]);
        }
      }
      newton_direction(qp, sol);
      double alpha = opt_.step_fraction * max_step(sol);
      if (alpha > 1.0) alpha = 1.0;
      take_step(sol, alpha);
    }
  }

  /// Split solve, for real-time iteration: everything of the first interior-point iteration
  /// that does not depend on x_0 (warm-start initialisation from `sol` and the first Riccati
  /// factorisation — x_0 only enters the right-hand side). Call solve(qp, sol, kPrepared)
  /// next, after changing nothing but qp.x0. Real-time safe (noexcept, no allocation).
  void prepare(const Qp& qp, Solution& sol) noexcept {
    init_bounds(qp);
    initialise(qp, sol, sol.valid);
    prepared_ = factorise(qp, sol);
  }

 private:
  static constexpr std::size_t idx(int k) noexcept { return static_cast<std::size_t>(k); }

  // Bound vectors on z_k = [u_k; x_k] with 0/1 masks for finite bounds.
  void init_bounds(const Qp& qp) noexcept {
    n_bounds_ = 0;
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      VecZ lb, ub;
      if (k < N) { lb.template head<NU>() = qp.u_lb[i]; ub.template head<NU>() = qp.u_ub[i]; }
      else { lb.template head<NU>().setConstant(-kInf); ub.template head<NU>().setConstant(kInf); }
      if (k > 0) { lb.template tail<NX>() = qp.x_lb[i]; ub.template tail<NX>() = qp.x_ub[i]; }
      else { lb.template tail<NX>().setConstant(-kInf); ub.template tail<NX>().setConstant(kInf); }
      for (int j = 0; j < NZ; ++j) {
        const bool fl = std::isfinite(lb(j));
        const bool fu = std::isfinite(ub(j));
        m_l_[i](j) = fl ? 1.0 : 0.0;
        m_u_[i](j) = fu ? 1.0 : 0.0;
        lb_[i](j) = fl ? lb(j) : 0.0;
        ub_[i](j) = fu ? ub(j) : 0.0;
        n_bounds_ += (fl ? 1 : 0) + (fu ? 1 : 0);
      }
      if constexpr (NG > 0) {
        for (int j = 0; j < NG; ++j) {
          const bool fl = std::isfinite(qp.d_lb[i](j));
          const bool fu = std::isfinite(qp.d_ub[i](j));
          mg_l_[i](j) = fl ? 1.0 : 0.0;
          mg_u_[i](j) = fu ? 1.0 : 0.0;
          glb_[i](j) = fl ? qp.d_lb[i](j) : 0.0;
          gub_[i](j) = fu ? qp.d_ub[i](j) : 0.0;
          n_bounds_ += (fl ? 1 : 0) + (fu ? 1 : 0);
        }
      }
    }
  }

  // General rows at stage k: D_k z_k = Dx_k x_k + Du_k u_k (no u at k = N).
  VecG g_of(const Qp& qp, const Solution& sol, int k) const noexcept {
    const auto i = idx(k);
    VecG g = qp.Dx[i].template leftCols<NGX>() * sol.x[i].template head<NGX>();
    if (k < N) g.noalias() += qp.Du[i] * sol.u[i];
    return g;
  }

  // Largest violation of a general row by the current primal (early exits report it).
  double general_violation(const Qp& qp, const Solution& sol) const noexcept {
    double v = 0.0;
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      const VecG g = g_of(qp, sol, k);
      for (int j = 0; j < NG; ++j) {
        if (mg_l_[i](j) > 0.0) v = std::fmax(v, glb_[i](j) - g(j));
        if (mg_u_[i](j) > 0.0) v = std::fmax(v, g(j) - gub_[i](j));
      }
    }
    return v;
  }

  VecZ z_of(const Solution& sol, int k) const noexcept {
    VecZ z;
    if (k < N) z.template head<NU>() = sol.u[idx(k)]; else z.template head<NU>().setZero();
    z.template tail<NX>() = sol.x[idx(k)];
    return z;
  }

  void initialise(const Qp& qp, Solution& sol, bool warm) noexcept {
    if (!warm) {
      for (int k = 0; k < N; ++k) { sol.u[idx(k)].setZero(); sol.pi[idx(k)].setZero(); }
      for (int k = 0; k <= N; ++k) sol.x[idx(k)].setZero();
    }
    sol.x[0] = qp.x0;
    // Cold: s = max(slack, 1), λ = 1. Warm (re-centring rule, chosen by measurement, see
    // QpOptions): a bound whose slack is below warm_start_slack_min (active or nearly so at
    // the previous solution) is re-opened to that slack with its multiplier raised to
    // ≥ warm_start_near_min; a bound farther away keeps its slack and its multiplier
    // (≥ warm_start_min), so inactive boxes add no complementarity.
    const double lam_far = warm ? opt_.warm_start_min : 1.0;
    const double s_near = warm ? std::fmax(opt_.warm_start_slack_min, opt_.warm_start_min) : 1.0;
    const double lam_near = warm ? std::fmax(opt_.warm_start_near_min, opt_.warm_start_min) : 1.0;
    auto start = [&](double slack, double lam_prev, double& s, double& l) noexcept {
      const double lp = warm ? lam_prev : 1.0;
      if (slack < s_near) {
        s = s_near;
        l = lp > lam_near ? lp : lam_near;
      } else {
        s = slack;
        l = lp > lam_far ? lp : lam_far;
      }
    };
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      const VecZ z = z_of(sol, k);
      for (int j = 0; j < NZ; ++j) {
        if (m_l_[i](j) > 0.0) {
          start(z(j) - lb_[i](j), sol.lam_lb[i](j), sol.s_lb[i](j), sol.lam_lb[i](j));
        } else {
          sol.s_lb[i](j) = 1.0;
          sol.lam_lb[i](j) = 0.0;
        }
        if (m_u_[i](j) > 0.0) {
          start(ub_[i](j) - z(j), sol.lam_ub[i](j), sol.s_ub[i](j), sol.lam_ub[i](j));
        } else {
          sol.s_ub[i](j) = 1.0;
          sol.lam_ub[i](j) = 0.0;
        }
      }
      if constexpr (NG > 0) {
        const VecG g = g_of(qp, sol, k);
        for (int j = 0; j < NG; ++j) {
          if (mg_l_[i](j) > 0.0) {
            start(g(j) - glb_[i](j), sol.lam_glb[i](j), sol.s_glb[i](j), sol.lam_glb[i](j));
          } else {
            sol.s_glb[i](j) = 1.0;
            sol.lam_glb[i](j) = 0.0;
          }
          if (mg_u_[i](j) > 0.0) {
            start(gub_[i](j) - g(j), sol.lam_gub[i](j), sol.s_gub[i](j), sol.lam_gub[i](j));
          } else {
            sol.s_gub[i](j) = 1.0;
            sol.lam_gub[i](j) = 0.0;
          }
        }
      }
    }
  }

  // KKT residuals of the current iterate; returns μ = mean s·λ.
  double residuals(const Qp& qp, const Solution& sol, QpInfo& info) noexcept {
    double rs = 0.0, re = 0.0, comp = 0.0, cmax = 0.0;
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      VecZ g;
      if (k < N) {
        g.template head<NU>() = qp.R[i] * sol.u[i] + qp.S[i] * sol.x[i] + qp.r[i] +
                                qp.B[i].transpose() * sol.pi[i];
        dyn_[i] = qp.A[i] * sol.x[i] + qp.B[i] * sol.u[i] + qp.b[i] - sol.x[i + 1];
        re = std::fmax(re, dyn_[i].template lpNorm<Eigen::Infinity>());
      } else {
        g.template head<NU>().setZero();
      }
      if (k > 0) {
        VecX gx = qp.Q[i] * sol.x[i] + qp.q[i] - sol.pi[i - 1];
        if (k < N) gx.noalias() += qp.S[i].transpose() * sol.u[i] + qp.A[i].transpose() * sol.pi[i];
        g.template tail<NX>() = gx;
      } else {
        g.template tail<NX>().setZero();
      }
      g += sol.lam_ub[i] - sol.lam_lb[i];
      if constexpr (NG > 0) {
        const VecG dl = sol.lam_gub[i] - sol.lam_glb[i];
        if (k < N) g.template head<NU>().noalias() += qp.Du[i].transpose() * dl;
        if (k > 0)
          g.template segment<NGX>(NU).noalias() += qp.Dx[i].template leftCols<NGX>().transpose() * dl;
        const VecG gv = g_of(qp, sol, k);
        rgl_[i] = (gv - glb_[i] - sol.s_glb[i]).cwiseProduct(mg_l_[i]);
        rgu_[i] = (gub_[i] - gv - sol.s_gub[i]).cwiseProduct(mg_u_[i]);
        re = std::fmax(re, rgl_[i].template lpNorm<Eigen::Infinity>());
        re = std::fmax(re, rgu_[i].template lpNorm<Eigen::Infinity>());
        comp += sol.s_glb[i].dot(sol.lam_glb[i]) + sol.s_gub[i].dot(sol.lam_gub[i]);
        cmax = std::fmax(cmax, sol.s_glb[i].cwiseProduct(sol.lam_glb[i]).maxCoeff());
        cmax = std::fmax(cmax, sol.s_gub[i].cwiseProduct(sol.lam_gub[i]).maxCoeff());
      }
      rg_[i] = g;
      rs = std::fmax(rs, g.template lpNorm<Eigen::Infinity>());
      const VecZ z = z_of(sol, k);
      rl_[i] = (z - lb_[i] - sol.s_lb[i]).cwiseProduct(m_l_[i]);
      ru_[i] = (ub_[i] - z - sol.s_ub[i]).cwiseProduct(m_u_[i]);
      re = std::fmax(re, rl_[i].template lpNorm<Eigen::Infinity>());
      re = std::fmax(re, ru_[i].template lpNorm<Eigen::Infinity>());
      comp += sol.s_lb[i].dot(sol.lam_lb[i]) + sol.s_ub[i].dot(sol.lam_ub[i]);
      cmax = std::fmax(cmax, sol.s_lb[i].cwiseProduct(sol.lam_lb[i]).maxCoeff());
      cmax = std::fmax(cmax, sol.s_ub[i].cwiseProduct(sol.lam_ub[i]).maxCoeff());
    }
    const double mu = n_bounds_ > 0 ? comp / n_bounds_ : 0.0;
    info.res_stationarity = rs;
    info.res_equality = re;
    info.res_complementarity = cmax;
    return mu;
  }

  // Backward Riccati factorisation of the LQ problem with Hessian H + D.
  bool factorise(const Qp& qp, const Solution& sol) noexcept {
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      D_[i] = sol.lam_lb[i].cwiseQuotient(sol.s_lb[i]) + sol.lam_ub[i].cwiseQuotient(sol.s_ub[i]);
      if constexpr (NG > 0) {
        const VecG sig = sol.lam_glb[i].cwiseQuotient(sol.s_glb[i]) +
                         sol.lam_gub[i].cwiseQuotient(sol.s_gub[i]);
        SDx_[i].noalias() = sig.asDiagonal() * qp.Dx[i].template leftCols<NGX>();
        SDu_[i].noalias() = sig.asDiagonal() * qp.Du[i];
      }
    }
    P_[idx(N)] = qp.Q[idx(N)];
    P_[idx(N)].diagonal() += D_[idx(N)].template tail<NX>();
    if constexpr (NG > 0)
      P_[idx(N)].template topLeftCorner<NGX, NGX>().noalias() +=
          qp.Dx[idx(N)].template leftCols<NGX>().transpose() * SDx_[idx(N)];
    for (int k = N - 1; k >= 0; --k) {
      const auto i = idx(k);
      const MatXX& Pn = P_[i + 1];
      PB_.noalias() = Pn * qp.B[i];
      MatUU Rb = qp.R[i];
      Rb.noalias() += qp.B[i].transpose() * PB_;
      Rb.diagonal() += D_[i].template head<NU>();
      if constexpr (NG > 0) Rb.noalias() += qp.Du[i].transpose() * SDu_[i];  // Duᵀ Σ Du
      chol_[i].compute(Rb);
      if (chol_[i].info() != Eigen::Success) return false;
      if (k == 0) break;  // dx_0 = 0: stage 0 needs only the input block
      const auto Ab = qp.A[i].template bottomRows<NR>();
      // PA = P A with A = [I 0; A_b]: PA = P_(:,b) A_b + [P_(:,top) 0].
      PA_.noalias() = Pn.template rightCols<NR>() * Ab;
      if constexpr (NI > 0) PA_.template leftCols<NI>() += Pn.template leftCols<NI>();
      MatUX Sb = qp.S[i];
      Sb.noalias() += qp.B[i].transpose() * PA_;
      if constexpr (NG > 0)
        Sb.template leftCols<NGX>().noalias() += qp.Du[i].transpose() * SDx_[i];  // Duᵀ Σ Dx
      K_[i] = -chol_[i].solve(Sb);
      MatXX& P = P_[i];
      P = qp.Q[i];
      if constexpr (NG > 0)
        P.template topLeftCorner<NGX, NGX>().noalias() +=
            qp.Dx[i].template leftCols<NGX>().transpose() * SDx_[i];  // Dxᵀ Σ Dx
      P.noalias() += Ab.transpose() * PA_.template bottomRows<NR>();  // Aᵀ(PA)
      if constexpr (NI > 0) P.template topRows<NI>() += PA_.template topRows<NI>();
      P.noalias() += Sb.transpose() * K_[i];
      P.diagonal() += D_[i].template tail<NX>();
      P = 0.5 * (P + P.transpose()).eval();
    }
    return true;
  }

  // Solve the Newton system for the current rc_l_/rc_u_ (complementarity right-hand sides)
  // with the factorisation from factorise(); fills dx/du/dpi and ds/dλ.
  void newton_direction(const Qp& qp, const Solution& sol) noexcept {
    // Modified gradient g̃ = r_g + (r_cl + λ_l r_l)/s_l − (r_cu + λ_u r_u)/s_u.
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      gt_[i] = rg_[i] + (rc_l_[i] + sol.lam_lb[i].cwiseProduct(rl_[i])).cwiseQuotient(sol.s_lb[i]) -
               (rc_u_[i] + sol.lam_ub[i].cwiseProduct(ru_[i])).cwiseQuotient(sol.s_ub[i]);
      if constexpr (NG > 0) {
        const VecG w = (rcg_l_[i] + sol.lam_glb[i].cwiseProduct(rgl_[i])).cwiseQuotient(sol.s_glb[i]) -
                       (rcg_u_[i] + sol.lam_gub[i].cwiseProduct(rgu_[i])).cwiseQuotient(sol.s_gub[i]);
        if (k < N) gt_[i].template head<NU>().noalias() += qp.Du[i].transpose() * w;
        if (k > 0)
          gt_[i].template segment<NGX>(NU).noalias() += qp.Dx[i].template leftCols<NGX>().transpose() * w;
      }
    }
    p_[idx(N)] = gt_[idx(N)].template tail<NX>();
    for (int k = N - 1; k >= 0; --k) {
      const auto i = idx(k);
      VecX t = p_[i + 1];
      t.noalias() += P_[i + 1] * dyn_[i];
      VecU ru = gt_[i].template head<NU>();
      ru.noalias() += qp.B[i].transpose() * t;
      kff_[i] = -chol_[i].solve(ru);
      if (k == 0) break;
      VecX p = gt_[i].template tail<NX>();
      p.noalias() += qp.A[i].transpose() * t;
      p.noalias() += K_[i].transpose() * ru;
      p_[i] = p;
    }
    dx_[0].setZero();
    for (int k = 0; k < N; ++k) {
      const auto i = idx(k);
      du_[i] = kff_[i];
      if (k > 0) du_[i].noalias() += K_[i] * dx_[i];
      VecX xn = dyn_[i];
      xn.noalias() += qp.A[i] * dx_[i];
      xn.noalias() += qp.B[i] * du_[i];
      dx_[i + 1] = xn;
      dpi_[i] = p_[i + 1];
      dpi_[i].noalias() += P_[i + 1] * dx_[i + 1];
    }
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      VecZ dz;
      if (k < N) dz.template head<NU>() = du_[i]; else dz.template head<NU>().setZero();
      dz.template tail<NX>() = dx_[i];
      ds_l_[i] = (dz + rl_[i]).cwiseProduct(m_l_[i]);
      ds_u_[i] = (ru_[i] - dz).cwiseProduct(m_u_[i]);
      dl_l_[i] = -(rc_l_[i] + sol.lam_lb[i].cwiseProduct(ds_l_[i])).cwiseQuotient(sol.s_lb[i]);
      dl_u_[i] = -(rc_u_[i] + sol.lam_ub[i].cwiseProduct(ds_u_[i])).cwiseQuotient(sol.s_ub[i]);
      if constexpr (NG > 0) {
        VecG dg = qp.Dx[i].template leftCols<NGX>() * dx_[i].template head<NGX>();  // dx_0 = 0
        if (k < N) dg.noalias() += qp.Du[i] * du_[i];
        dsg_l_[i] = (dg + rgl_[i]).cwiseProduct(mg_l_[i]);
        dsg_u_[i] = (rgu_[i] - dg).cwiseProduct(mg_u_[i]);
        dlg_l_[i] = -(rcg_l_[i] + sol.lam_glb[i].cwiseProduct(dsg_l_[i])).cwiseQuotient(sol.s_glb[i]);
        dlg_u_[i] = -(rcg_u_[i] + sol.lam_gub[i].cwiseProduct(dsg_u_[i])).cwiseQuotient(sol.s_gub[i]);
      }
    }
  }

  // Largest α keeping s + α ds ≥ 0 and λ + α dλ ≥ 0 (capped at 1e3).
  double max_step(const Solution& sol) const noexcept {
    double a = 1e3;
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      for (int j = 0; j < NZ; ++j) {
        if (ds_l_[i](j) < 0.0) a = std::fmin(a, -sol.s_lb[i](j) / ds_l_[i](j));
        if (dl_l_[i](j) < 0.0) a = std::fmin(a, -sol.lam_lb[i](j) / dl_l_[i](j));
        if (ds_u_[i](j) < 0.0) a = std::fmin(a, -sol.s_ub[i](j) / ds_u_[i](j));
        if (dl_u_[i](j) < 0.0) a = std::fmin(a, -sol.lam_ub[i](j) / dl_u_[i](j));
      }
      if constexpr (NG > 0) {
        for (int j = 0; j < NG; ++j) {
          if (dsg_l_[i](j) < 0.0) a = std::fmin(a, -sol.s_glb[i](j) / dsg_l_[i](j));
          if (dlg_l_[i](j) < 0.0) a = std::fmin(a, -sol.lam_glb[i](j) / dlg_l_[i](j));
          if (dsg_u_[i](j) < 0.0) a = std::fmin(a, -sol.s_gub[i](j) / dsg_u_[i](j));
          if (dlg_u_[i](j) < 0.0) a = std::fmin(a, -sol.lam_gub[i](j) / dlg_u_[i](j));
        }
      }
    }
    return a;
  }

  // Early exit: clamp the primal (u_k, x_k for k ≥ 1) onto the boxes, so that whatever is
  // applied respects every hard bound; the dynamics residual stays (reported in QpInfo).
  void project_primal(Solution& sol) const noexcept {
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      for (int j = 0; j < NZ; ++j) {
        const bool u_part = j < NU;
        if (u_part ? k == N : k == 0) continue;
        double& v = u_part ? sol.u[i](j) : sol.x[i](j - NU);
        if (m_l_[i](j) > 0.0 && v < lb_[i](j)) v = lb_[i](j);
        if (m_u_[i](j) > 0.0 && v > ub_[i](j)) v = ub_[i](j);
      }
    }
  }

  void take_step(Solution& sol, double a) const noexcept {
    for (int k = 0; k < N; ++k) {
      const auto i = idx(k);
      sol.u[i] += a * du_[i];
      sol.x[i + 1] += a * dx_[i + 1];
      sol.pi[i] += a * dpi_[i];
    }
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      sol.s_lb[i] += a * ds_l_[i];
      sol.s_ub[i] += a * ds_u_[i];
      sol.lam_lb[i] += a * dl_l_[i];
      sol.lam_ub[i] += a * dl_u_[i];
      if constexpr (NG > 0) {
        sol.s_glb[i] += a * dsg_l_[i];
        sol.s_gub[i] += a * dsg_u_[i];
        sol.lam_glb[i] += a * dlg_l_[i];
        sol.lam_gub[i] += a * dlg_u_[i];
      }
    }
  }

  QpOptions opt_;
  bool prepared_{false};
  double full_iter_us_{0.0};  // deadline: cost estimate of one full iteration (see solve())
  int n_bounds_{0};
  // Bounds and masks on z_k = [u_k; x_k].
  StageArray<VecZ, N + 1> lb_, ub_, m_l_, m_u_;
  // Residuals.
  StageArray<VecZ, N + 1> rg_, rl_, ru_, rc_l_, rc_u_, gt_, D_;
  StageArray<VecX, N> dyn_;
  // Riccati factorisation.
  StageArray<MatXX, N + 1> P_;
  StageArray<MatUX, N> K_;
  StageArray<Eigen::LLT<MatUU>, N> chol_;
  MatXX PA_;
  MatXU PB_;
  StageArray<VecX, N + 1> p_;
  StageArray<VecU, N> kff_;
  // Search direction.
  StageArray<VecX, N + 1> dx_;
  StageArray<VecU, N> du_;
  StageArray<VecX, N> dpi_;
  StageArray<VecZ, N + 1> ds_l_, ds_u_, dl_l_, dl_u_;
  // General rows (zero-sized for NG = 0): bounds and masks, residuals, Σ·D, direction.
  StageArray<VecG, N + 1> glb_, gub_, mg_l_, mg_u_, rgl_, rgu_, rcg_l_, rcg_u_;
  StageArray<Eigen::Matrix<double, NG, NGX>, N + 1> SDx_;
  StageArray<typename Qp::MatGU, N + 1> SDu_;
  StageArray<VecG, N + 1> dsg_l_, dsg_u_, dlg_l_, dlg_u_;
};

}  // namespace omav::qp
