#pragma once
// Stage-wise optimal-control QP (OCP-QP) with box constraints, the problem class the NMPC's
// real-time iteration produces (Frison & Diehl, "HPIPM", IFAC 2020, eq. 1):
//
//   min  Σ_{k=0}^{N-1} ½[x_k;u_k]ᵀ[Q_k S_kᵀ; S_k R_k][x_k;u_k] + q_kᵀx_k + r_kᵀu_k
//        + ½ x_Nᵀ Q_N x_N + q_Nᵀ x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k + b_k,   x_0 = x̂_0 (fixed),
//        u_lb_k ≤ u_k ≤ u_ub_k (k < N),  x_lb_k ≤ x_k ≤ x_ub_k (1 ≤ k ≤ N),
//        d_lb_k ≤ Dx_k x_k + Du_k u_k ≤ d_ub_k  (NG general rows per stage, 0 ≤ k ≤ N;
//                                                 Du_N unused; at k = 0 Dx_0 x̂_0 is a constant).
// An infinite bound means "unbounded" for that component (a general row with both bounds
// infinite costs nothing but its flops). NG = 0 (the default) is the box-only problem: the
// general-constraint members are then zero-sized and every use of them compiles away.
// All storage is fixed-size.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

namespace omav::qp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// std::array indexed by stage, sized by an int template parameter.
template <class T, int n>
using StageArray = std::array<T, static_cast<std::size_t>(n)>;

template <int NX, int NU, int N, int NG = 0>
struct OcpQp {
  static_assert(NX > 0 && NU > 0 && N > 0 && NG >= 0, "OCP-QP sizes must be positive");
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatGX = Eigen::Matrix<double, NG, NX>;
  using MatGU = Eigen::Matrix<double, NG, NU>;
  using VecG = Eigen::Matrix<double, NG, 1>;

  StageArray<MatXX, N> A;
  StageArray<MatXU, N> B;
  StageArray<VecX, N> b;
  StageArray<MatXX, N + 1> Q;  // Q[0] is unused (x_0 is fixed) but kept for uniform indexing
  StageArray<MatUX, N> S;
  StageArray<MatUU, N> R;
  StageArray<VecX, N + 1> q;
  StageArray<VecU, N> r;
  StageArray<VecX, N + 1> x_lb, x_ub;  // [0] unused
  StageArray<VecU, N> u_lb, u_ub;
  StageArray<MatGX, N + 1> Dx;        // general rows (NG > 0 only)
  StageArray<MatGU, N + 1> Du;        // [N] unused
  StageArray<VecG, N + 1> d_lb, d_ub;
  VecX x0;

  /// Zero cost and dynamics, no bounds. Not real-time (touches ~all memory once).
  void set_zero() noexcept {
    for (int k = 0; k < N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      A[i].setZero(); B[i].setZero(); b[i].setZero(); S[i].setZero(); R[i].setZero();
      r[i].setZero(); u_lb[i].setConstant(-kInf); u_ub[i].setConstant(kInf);
    }
    for (int k = 0; k <= N; ++k) {
      const auto i = static_cast<std::size_t>(k);
      Q[i].setZero(); q[i].setZero(); x_lb[i].setConstant(-kInf); x_ub[i].setConstant(kInf);
      Dx[i].setZero(); Du[i].setZero(); d_lb[i].setConstant(-kInf); d_ub[i].setConstant(kInf);
    }
    x0.setZero();
  }
};

/// Primal-dual iterate, kept between solves for warm starting. Bound slacks/multipliers are
/// stored per stage on z_k = [u_k; x_k] (u part unused at k = N, x part unused at k = 0);
/// those of the general rows per stage on g_k = Dx_k x_k + Du_k u_k.
template <int NX, int NU, int N, int NG = 0>
struct OcpQpSolution {
  static constexpr int NZ = NX + NU;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using VecZ = Eigen::Matrix<double, NZ, 1>;
  using VecG = Eigen::Matrix<double, NG, 1>;
  StageArray<VecX, N + 1> x;
  StageArray<VecU, N> u;
  StageArray<VecX, N> pi;            // multiplier of x_{k+1} = A_k x_k + B_k u_k + b_k
  StageArray<VecZ, N + 1> lam_lb, lam_ub, s_lb, s_ub;
  StageArray<VecG, N + 1> lam_glb, lam_gub, s_glb, s_gub;  // general rows (NG > 0)
  bool valid{false};                 // holds an iterate usable for warm start
};

enum class QpStatus : std::uint8_t {
  kSolved = 0,        // all KKT residuals below tolerance
  kMaxIterations,     // iteration cap reached: early exit, primal projected onto the boxes
  kNumericalFailure,  // NaN/Inf or a non-positive-definite reduced Hessian
  kDeadline,          // time budget ended: early exit, primal projected onto the boxes
};

inline const char* to_string(QpStatus s) noexcept {
  switch (s) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kNumericalFailure: return "numerical_failure";
    case QpStatus::kDeadline: return "deadline";
  }
  return "unknown";
}

struct QpOptions {
  int max_iterations{30};
  double tol_stationarity{1e-8};    // ∞-norm of ∇ₓL
  double tol_equality{1e-8};        // ∞-norm of dynamics and bound (z − lb − s) residuals
  double tol_complementarity{1e-8}; // max over bounds of s·λ
  double step_fraction{0.995};      // fraction-to-boundary τ
  double warm_start_min{1e-4};      // warm start: multipliers pushed to ≥ this
  // Warm start: slacks pushed to ≥ this (in the bound's unit). A slack that was ~0 at the
  // previous solution (an active bound) would block every step once the active set moves
  // (fraction-to-boundary); re-opening it to a modest value lets the Newton step move the
  // bound's primal freely while the infeasible-start residual z − lb − s is removed.
  // ≤ warm_start_min (with warm_start_near_min ≤ warm_start_min) reproduces the old single
  // floor on slacks and multipliers.
  double warm_start_slack_min{1e-4};
  double warm_start_near_min{1e-4};  // warm start: multiplier floor of those re-opened bounds
};

/// Optional time budget of one solve(). Core has no clock: `now_us` is injected (a monotonic
/// clock of the caller's choice, µs). solve() stops before an iteration when the time spent
/// plus the longer of the longest iteration so far and the solver's running estimate of a
/// full iteration (factorisation included; kept across solves, since the prepared first
/// iteration of a kPrepared solve has none) would exceed `budget_us`. Not owned; must
/// outlive solve().
struct QpDeadline {
  double (*now_us)(void* ctx) noexcept{nullptr};
  void* ctx{nullptr};
  double budget_us{0.0};  // ≤ 0: no budget
  bool active() const noexcept { return now_us != nullptr && budget_us > 0.0; }
};

struct QpInfo {
  QpStatus status{QpStatus::kNumericalFailure};
  int iterations{0};
  double res_stationarity{0.0};
  double res_equality{0.0};
  double res_complementarity{0.0};
  // kMaxIterations/kDeadline: the residuals above are those of the last interior iterate;
  // its primal (x, u) was then projected onto the boxes, so every box bound holds exactly.
  // General rows (NG > 0) cannot be projected that way: they hold to general_violation.
  bool early_exit{false};
  double general_violation{0.0};  // max over general rows of the bound violation (NG > 0)
  double kkt_residual() const noexcept {
    double m = res_stationarity > res_equality ? res_stationarity : res_equality;
    return m > res_complementarity ? m : res_complementarity;
  }
};

}  // namespace omav::qp
