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
//  * the recursion is arranged for few flops (issue 14 item 1): with C_k = [B_k A_k] and
//    P = P_{k+1}, one product W = P·C_k and one lower-triangle product G = H_k + C_kᵀW
//    (= [R̃ S̃ᵀ; S̃ Q̃] of Frison & Diehl's Riccati recursion) give all three blocks; the
//    Cholesky factor L of R̃ and V = S̃ᵀL⁻ᵀ are one panel factorisation of G's first NU
//    columns, and P_k = Q̃ − V·Vᵀ is a symmetric rank-NU downdate (lower triangle). K = −L⁻ᵀVᵀ
//    is never formed: the substitutions apply L and V. C_kᵀ is copied once per solve (it does
//    not depend on the barrier), so that every product is a register-blocked fixed-size
//    kernel (fixed_kernels.hpp) over contiguous columns;
//  * x_0 is fixed and eliminated (dx_0 = 0);
//  * NG general rows per stage, d_lb ≤ D_k z_k ≤ d_ub with D_k = [Du_k Dx_k] on z_k = [u_k; x_k]
//    (template parameter, default 0): their slacks and multipliers are eliminated the same
//    way, adding D_kᵀ Σ_k D_k (Σ = λ_l/s_l + λ_u/s_u per row) to the stage blocks R, S, Q and
//    D_kᵀ(...) to the modified gradient. With NG = 0 all of it is `if constexpr`'d away: the
//    box-only solver is compiled exactly as before.
// Everything is fixed-size: the solver object holds all workspace, solve() never allocates.
#include <Eigen/Core>
#include <cassert>
#include <cmath>

#include "core/qp/fixed_kernels.hpp"
#include "core/qp/ocp_qp.hpp"

namespace omav::qp {

enum class WarmStart : std::uint8_t {
  kCold,        // start from zero primal, unit slacks/multipliers
  kPrimalDual,  // start from `sol` (x, u, π, λ); slacks recomputed from the primal
  kPrepared,    // continue from prepare(): initialisation and first factorisation done
};

/// Structure hints (bit flags, template parameter `Hints` of RiccatiIpm). Each is a promise
/// about every QP passed to the solver, which then skips work that the structure makes zero;
/// satisfies_structure(qp) checks it (and solve()/prepare() assert it in debug builds). The
/// hint-free solver (Hints = 0) gives the same iterates to rounding (tests/core/qp).
enum QpStructure : unsigned {
  kNoStructure = 0,
  /// The first NI rows of every B_k are [diag(β_k) 0] (NI ≤ NU): the integrator states are
  /// driven each by one input, x_{k+1,j} = x_{k,j} + β_{k,j} u_{k,j} + b_{k,j} together with NI.
  kIntegratorInputs = 1u,
  kZeroS = 2u,       ///< every S_k is zero (no cross term of input and state in the cost)
  kDiagonalR = 4u,   ///< every R_k is diagonal
};

/// NI (optional structure hint): the first NI rows of every A_k are [I 0] (states that are
/// pure integrators of the input, such as the NMPC's wrench states); the Riccati products with
/// A then skip them (≈20 % fewer flops for the NMPC). The solver relies on it: pass 0 unless
/// it holds exactly.
/// NG: general rows per stage (ocp_qp.hpp). NGX (structure hint): every Dx_k is zero beyond
/// its first NGX columns (the NMPC's envelope rows see only the wrench, 6 of 19 states); the
/// barrier products Dxᵀ Σ Dx then touch only that block. The solver relies on it as on NI.
/// Hints: QpStructure flags (above).
template <int NX, int NU, int N, int NI = 0, int NG = 0, int NGX = NX, unsigned Hints = 0>
class RiccatiIpm {
 public:
  static_assert(NI >= 0 && NI < NX, "NI leading integrator rows must leave a dense block");
  static_assert(NG >= 0, "NG general rows per stage");
  static_assert(NGX > 0 && NGX <= NX, "NGX leading state columns of Dx");
  static_assert((Hints & ~7u) == 0, "unknown QpStructure flag");
  static_assert((Hints & kIntegratorInputs) == 0 || (NI > 0 && NI <= NU),
                "kIntegratorInputs needs 0 < NI <= NU integrator rows");
  static constexpr bool kBInt = (Hints & kIntegratorInputs) != 0;
  static constexpr bool kS0 = (Hints & kZeroS) != 0;
  static constexpr bool kRDiag = (Hints & kDiagonalR) != 0;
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
    assert(satisfies_structure(qp) && "QP violates the solver's structure hints");
    if (!pre) {
      cache_dynamics(qp);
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
    assert(satisfies_structure(qp) && "QP violates the solver's structure hints");
    cache_dynamics(qp);
    init_bounds(qp);
    initialise(qp, sol, sol.valid);
    prepared_ = factorise(qp, sol);
  }

  /// Whether `qp` has every structure that the template parameters promise (NI integrator
  /// rows of A, NGX leading columns of Dx, the QpStructure Hints), exactly (zeros are zeros).
  /// The solver relies on them without looking; solve() and prepare() assert this in debug
  /// builds. Not real-time (O(N·NX²)); for tests and start-up checks.
  static bool satisfies_structure(const Qp& qp) noexcept {
    for (int k = 0; k < N; ++k) {
      const auto i = idx(k);
      for (int r = 0; r < NI; ++r) {
        for (int c = 0; c < NX; ++c)
          if (qp.A[i](r, c) != (r == c ? 1.0 : 0.0)) return false;
        if constexpr (kBInt)
          for (int c = 0; c < NU; ++c)
            if (c != r && qp.B[i](r, c) != 0.0) return false;
      }
      if constexpr (kS0)
        if (!(qp.S[i].array() == 0.0).all()) return false;
      if constexpr (kRDiag)
        for (int r = 0; r < NU; ++r)
          for (int c = 0; c < NU; ++c)
            if (r != c && qp.R[i](r, c) != 0.0) return false;
    }
    if constexpr (NG > 0 && NGX < NX)
      for (int k = 0; k <= N; ++k)
        if (!(qp.Dx[idx(k)].template rightCols<NX - NGX>().array() == 0.0).all()) return false;
    return true;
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

  // C_kᵀ = [B_k A_k]ᵀ (NZ × NX) for every stage: constant over a solve (it does not depend on
  // the barrier), copied once so that the kernels read the rows of C as contiguous columns.
  void cache_dynamics(const Qp& qp) noexcept {
    for (int k = 0; k < N; ++k) {
      const auto i = idx(k);
      Ct_[i].template topRows<NU>() = qp.B[i].transpose();
      Ct_[i].template bottomRows<NX>() = qp.A[i].transpose();
    }
  }

  // out[0, NC) += (C_kᵀ v)[0, NC): NC = NZ gives [B_kᵀv; A_kᵀv], NC = NU gives B_kᵀv alone.
  // Rows NI.. of C are dense; its first NI rows are [B_top I 0] (B_top = [diag(β) 0] with
  // kIntegratorInputs).
  template <int NC>
  void ct_times(int k, const VecX& v, double* out) const noexcept {
    const double* ct = Ct_[idx(k)].data();
    kern::gemv<NC, NR>(out, ct + NI * NZ, NZ, v.data() + NI);
    if constexpr (NI > 0) {
      if constexpr (kBInt) {
        for (int j = 0; j < NI; ++j) out[j] += ct[j + j * NZ] * v(j);
      } else {
        kern::gemv<NU, NI>(out, ct, NZ, v.data());
      }
      if constexpr (NC > NU)
        for (int j = 0; j < NI; ++j) out[NU + j] += v(j);
    }
  }

  // out += A_k x.
  void a_times(const Qp& qp, int k, const VecX& x, VecX& out) const noexcept {
    kern::gemv<NR, NX>(out.data() + NI, qp.A[idx(k)].data() + NI, NX, x.data());
    if constexpr (NI > 0) out.template head<NI>() += x.template head<NI>();
  }

  // out += B_k u.
  void b_times(const Qp& qp, int k, const VecU& u, VecX& out) const noexcept {
    const double* b = qp.B[idx(k)].data();
    if constexpr (kBInt) {
      kern::gemv<NR, NU>(out.data() + NI, b + NI, NX, u.data());
      for (int j = 0; j < NI; ++j) out(j) += b[j + j * NX] * u(j);
    } else {
      kern::gemv<NX, NU>(out.data(), b, NX, u.data());
    }
  }

  // KKT residuals of the current iterate; returns μ = mean s·λ.
  double residuals(const Qp& qp, const Solution& sol, QpInfo& info) noexcept {
    double rs = 0.0, re = 0.0, comp = 0.0, cmax = 0.0;
    for (int k = 0; k <= N; ++k) {
      const auto i = idx(k);
      VecZ g;
      VecZ cpi = VecZ::Zero();  // C_kᵀ π_k = [B_kᵀ π_k; A_kᵀ π_k]
      if (k == 0) ct_times<NU>(k, sol.pi[i], cpi.data());
      else if (k < N) ct_times<NZ>(k, sol.pi[i], cpi.data());
      if (k < N) {
        VecU gu = qp.r[i] + cpi.template head<NU>();
        if constexpr (kRDiag) gu += qp.R[i].diagonal().cwiseProduct(sol.u[i]);
        else kern::gemv<NU, NU>(gu.data(), qp.R[i].data(), NU, sol.u[i].data());
        if constexpr (!kS0) kern::gemv<NU, NX>(gu.data(), qp.S[i].data(), NU, sol.x[i].data());
        g.template head<NU>() = gu;
        VecX d = qp.b[i] - sol.x[i + 1];
        a_times(qp, k, sol.x[i], d);
        b_times(qp, k, sol.u[i], d);
        dyn_[i] = d;
        re = std::fmax(re, d.template lpNorm<Eigen::Infinity>());
      } else {
        g.template head<NU>().setZero();
      }
      if (k > 0) {
        VecX gx = qp.q[i] - sol.pi[i - 1];
        kern::gemv<NX, NX>(gx.data(), qp.Q[i].data(), NX, sol.x[i].data());
        if (k < N) {
          gx += cpi.template tail<NX>();
          if constexpr (!kS0) gx.noalias() += qp.S[i].transpose() * sol.u[i];
        }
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
    for (int k = N - 1; k > 0; --k)
      if (!riccati_stage<false>(qp, k)) return false;
    return riccati_stage<true>(qp, 0);  // dx_0 = 0: stage 0 needs only the input block
  }

  // One step of the recursion, P_{k+1} → (L_k, V_k, P_k). kFirst (k = 0): L_0 only.
  template <bool kFirst>
  bool riccati_stage(const Qp& qp, int k) noexcept {
    constexpr int NC = kFirst ? NU : NZ;  // columns of C_k = [B_k A_k] that are needed
    const auto i = idx(k);
    const MatXX& Pn = P_[i + 1];
    const double* ct = Ct_[i].data();  // ct[j + l·NZ] = C(l, j)
    double* w = W_.data();
    double* g = G_.data();
    // W = P_{k+1} C: rows NI.. of C are dense, its first NI rows are [B_top I 0].
    W_.template leftCols<NC>().setZero();
    kern::gemm<NX, NC, NR>(w, NX, Pn.data() + NI * NX, NX, ct + NI * NZ, NZ, 1);
    if constexpr (NI > 0) {
      if constexpr (kBInt) {
        for (int j = 0; j < NI; ++j) W_.col(j) += ct[j + j * NZ] * Pn.col(j);
      } else {
        kern::gemm<NX, NU, NI>(w, NX, Pn.data(), NX, ct, NZ, 1);
      }
      if constexpr (!kFirst) W_.template middleCols<NI>(NU) += Pn.template leftCols<NI>();
    }
    // G = [R S; Sᵀ Q] + diag(D) (+ Dᵀ Σ D of the general rows) + Cᵀ W, lower triangle.
    G_.template topLeftCorner<NU, NU>() = qp.R[i];
    G_.diagonal().template head<NU>() += D_[i].template head<NU>();
    if constexpr (!kFirst) {
      if constexpr (kS0) G_.template block<NX, NU>(NU, 0).setZero();
      else G_.template block<NX, NU>(NU, 0) = qp.S[i].transpose();
      G_.template bottomRightCorner<NX, NX>() = qp.Q[i];
      G_.diagonal().template tail<NX>() += D_[i].template tail<NX>();
    }
    if constexpr (NG > 0) {
      G_.template topLeftCorner<NU, NU>().noalias() += qp.Du[i].transpose() * SDu_[i];
      if constexpr (!kFirst) {
        const auto Dx = qp.Dx[i].template leftCols<NGX>();
        G_.template block<NGX, NU>(NU, 0).noalias() += Dx.transpose() * SDu_[i];
        G_.template block<NGX, NGX>(NU, NU).noalias() += Dx.transpose() * SDx_[i];
      }
    }
    kern::gemm<NC, NC, NR, true>(g, NZ, ct + NI * NZ, NZ, w + NI, 1, NX);
    if constexpr (NI > 0) {
      if constexpr (kBInt) {
        for (int j = 0; j < NI; ++j) {
          const double beta = ct[j + j * NZ];
          for (int c = 0; c <= j; ++c) G_(j, c) += beta * W_(j, c);
        }
      } else {
        kern::gemm<NU, NU, NI, true>(g, NZ, ct, NZ, w, 1, NX);
      }
      if constexpr (!kFirst)
        for (int j = 0; j < NI; ++j)
          for (int c = 0; c <= NU + j; ++c) G_(NU + j, c) += W_(j, c);
    }
    // Panel Cholesky of G's first NU columns: L (rows 0..NU) and V = S̃ᵀ L⁻ᵀ (rows NU..).
    for (int j = 0; j < NU; ++j) {
      double* gj = g + j * NZ;
      for (int l = 0; l < j; ++l) {
        const double* gl = g + l * NZ;
        const double f = gl[j];
        for (int r = j; r < NC; ++r) gj[r] -= f * gl[r];
      }
      const double d = gj[j];
      if (!(d > 0.0)) return false;  // not positive definite (or NaN)
      const double s = std::sqrt(d);
      gj[j] = s;
      const double inv = 1.0 / s;
      for (int r = j + 1; r < NC; ++r) gj[r] *= inv;
    }
    L_[i] = G_.template topLeftCorner<NU, NU>().template triangularView<Eigen::Lower>();
    if constexpr (kFirst) return true;
    V_[i] = G_.template block<NX, NU>(NU, 0);
    Vt_[i] = V_[i].transpose();
    // P_k = Q̃ − V Vᵀ (lower triangle), then mirrored.
    kern::gemm<NX, NX, NU, true, true>(g + NU + NU * NZ, NZ, g + NU, NZ, g + NU, NZ, 1);
    P_[i] = G_.template bottomRightCorner<NX, NX>().template selfadjointView<Eigen::Lower>();
    return true;
  }

  // y = L⁻¹ r and y = L⁻ᵀ r for the lower-triangular factor L of R̃.
  static VecU lower_solve(const MatUU& L, VecU r) noexcept {
    for (int j = 0; j < NU; ++j) {
      r(j) /= L(j, j);
      for (int q = j + 1; q < NU; ++q) r(q) -= L(q, j) * r(j);
    }
    return r;
  }
  static VecU lower_transpose_solve(const MatUU& L, VecU r) noexcept {
    for (int j = NU - 1; j >= 0; --j) {
      for (int q = j + 1; q < NU; ++q) r(j) -= L(q, j) * r(q);
      r(j) /= L(j, j);
    }
    return r;
  }

  // Solve the Newton system for the current rc_l_/rc_u_ (complementarity right-hand sides)
  // with the factorisation from factorise(); fills dx/du/dpi and ds/dλ. With K = −L⁻ᵀVᵀ:
  // kff = −L⁻ᵀy, y = L⁻¹(g̃_u + Bᵀt); p_k = g̃_x + Aᵀt + Kᵀ(...) = g̃_x + Aᵀt − V y;
  // du_k = kff + K dx_k = −L⁻ᵀ(y + Vᵀdx_k).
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
      kern::gemv<NX, NX>(t.data(), P_[i + 1].data(), NX, dyn_[i].data());
      VecZ ctt = gt_[i];  // g̃ + C_kᵀ t
      if (k == 0) {
        ct_times<NU>(k, t, ctt.data());
        y_[i] = lower_solve(L_[i], ctt.template head<NU>());
        break;
      }
      ct_times<NZ>(k, t, ctt.data());
      y_[i] = lower_solve(L_[i], ctt.template head<NU>());
      VecX p = ctt.template tail<NX>();
      kern::gemv<NX, NU, true>(p.data(), V_[i].data(), NX, y_[i].data());
      p_[i] = p;
    }
    dx_[0].setZero();
    for (int k = 0; k < N; ++k) {
      const auto i = idx(k);
      VecU v = y_[i];
      if (k > 0) kern::gemv<NU, NX>(v.data(), Vt_[i].data(), NU, dx_[i].data());
      du_[i] = -lower_transpose_solve(L_[i], v);
      VecX xn = dyn_[i];
      if (k > 0) a_times(qp, k, dx_[i], xn);
      b_times(qp, k, du_[i], xn);
      dx_[i + 1] = xn;
      dpi_[i] = p_[i + 1];
      kern::gemv<NX, NX>(dpi_[i].data(), P_[i + 1].data(), NX, dx_[i + 1].data());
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
  // Riccati factorisation: C_kᵀ (per solve), P_k, the factor L_k of R̃_k, V_k = S̃_kᵀL_k⁻ᵀ
  // (and its transpose), scratch W = P_{k+1}C_k and G = H_k + C_kᵀW; p_k and y_k = L_k⁻¹(...).
  StageArray<Eigen::Matrix<double, NZ, NX>, N> Ct_;
  StageArray<MatXX, N + 1> P_;
  StageArray<MatUU, N> L_;
  StageArray<MatXU, N> V_;
  StageArray<MatUX, N> Vt_;
  Eigen::Matrix<double, NX, NZ> W_;
  Eigen::Matrix<double, NZ, NZ> G_;
  StageArray<VecX, N + 1> p_;
  StageArray<VecU, N> y_;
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
