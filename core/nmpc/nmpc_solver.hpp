#pragma once
// The paper's NMPC (eq. 9-15) by real-time iteration (Diehl, Bock, Schlöder 2005):
// multiple shooting on N intervals of Δt, RK4 with exact sensitivities per interval,
// Gauss-Newton Hessian of the least-squares cost, one OCP-QP per iteration solved by the
// Riccati interior-point method of core/qp. The work is split into
//   prepare(t_next)  – shift the previous solution to the new node times and linearise
//                      around it (integration, sensitivities, cost, bounds), before x0 is known;
//   feedback(x0)     – set the initial-state deviation and solve the QP (the latency path).
// The QP is posed in deviations (Δx, Δu) from the linearisation point. Failures (QP failed,
// NaN) leave the shifted previous solution in place and are reported; nothing non-finite is
// ever written to the trajectory. The node quaternions are renormalised when the solution is
// shifted in prepare() (not after a QP step, which would reopen the shooting gaps and keep SQP
// from converging), so |q| − 1 stays at the one-interval integration drift and never
// accumulates. N is compile-time (fixed memory); N = 10 and N = 20 are
// compiled in nmpc_solver.cpp, each without (NG = 0: the boxes of eq. 14-15 only) and with
// the actuator envelope (NG = kEnvelopeRows general rows per stage, wrench_envelope.hpp). All workspace lives in the object (~0.5 MB for N = 20: create
// it on the heap at start-up).
#include <cstdint>

#include "core/nmpc/nmpc_cost.hpp"
#include "core/nmpc/nmpc_model.hpp"
#include "core/nmpc/nmpc_params.hpp"
#include "core/nmpc/rk4_sensitivity.hpp"
#include "core/nmpc/terminal_weight.hpp"
#include "core/qp/riccati_ipm.hpp"
#include "core/reference/reference.hpp"

namespace omav::nmpc {

enum class NmpcStatus : std::uint8_t {
  kOk = 0,
  kQpNotConverged,  // QP ended early (iteration cap or time budget, see qp.status): the
                    // last iterate, made feasible for the boxes, was applied (envelope rows
                    // hold only to qp.general_violation then)
  kQpFailed,        // QP failed or produced non-finite values: shifted previous solution kept
  kInvalidInput,    // x0 not finite: nothing changed
};

inline const char* to_string(NmpcStatus s) noexcept {
  switch (s) {
    case NmpcStatus::kOk: return "ok";
    case NmpcStatus::kQpNotConverged: return "qp_not_converged";
    case NmpcStatus::kQpFailed: return "qp_failed";
    case NmpcStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

struct NmpcInfo {
  NmpcStatus status{NmpcStatus::kOk};
  qp::QpInfo qp;
  double step_norm{0.0};  // ∞-norm of the applied (Δx, Δu): SQP convergence measure
};

/// Size-independent interface, so that the controller can pick N at start-up.
class NmpcSolverBase {
 public:
  virtual ~NmpcSolverBase() = default;
  virtual int horizon() const noexcept = 0;
  /// Initial guess: every node at x0, zero wrench rates, node 0 at t0; then linearise.
  virtual void reset(double t0_s, const VecX& x0, const Reference& ref) noexcept = 0;
  /// Disturbance parameters (eq. 11: held over the horizon); used from the next linearisation.
  virtual void set_disturbance(const Disturbance& d) noexcept = 0;
  /// Preparation phase: shift to node 0 at t0_next and linearise. Real-time safe.
  virtual void prepare(double t0_next_s, const Reference& ref) noexcept = 0;
  /// Re-linearise at the current trajectory and node times (an extra SQP iteration's
  /// preparation). Real-time safe.
  virtual void linearise() noexcept = 0;
  /// Feedback phase: solve the QP for the measured x0 and update the trajectory.
  /// Real-time safe: noexcept, no allocation, no blocking.
  virtual NmpcInfo feedback(const VecX& x0) noexcept = 0;
  /// Clock of the feedback time budget (params.qp_feedback_budget_us), monotonic, µs; null:
  /// no time budget (the iteration cap still holds). Start-up only; `now_us` must be
  /// real-time safe.
  virtual void set_clock(double (*now_us)(void* ctx) noexcept, void* ctx) noexcept = 0;
  virtual const VecX& x(int k) const noexcept = 0;
  virtual const VecU& u(int k) const noexcept = 0;
  virtual double t0() const noexcept = 0;
  virtual double dt() const noexcept = 0;
};

template <int N, int NG = 0>
class NmpcSolver final : public NmpcSolverBase {
 public:
  static_assert(NG == 0 || NG == kEnvelopeRows, "general rows: none or the envelope's");
  using Qp = qp::OcpQp<kNx, kNu, N, NG>;
  using QpSolution = qp::OcpQpSolution<kNx, kNu, N, NG>;
  // f, τ rows of A are [I 0] and of B [Δt·I] (ḟ = u_f, τ̇ = u_τ: kIntegratorInputs); the
  // input cost is diagonal with no cross term (kDiagonalR, kZeroS, see linearise()); the
  // envelope rows see only the wrench (6 columns). The solver relies on all of it: its solve() and
  // prepare() assert it in debug builds, NmpcSolver.QpsHaveTheStructureTheirSolverIsHintedWith tests it.
  using QpSolver = qp::RiccatiIpm<kNx, kNu, N, 6, NG, 6,
                                  qp::kIntegratorInputs | qp::kZeroS | qp::kDiagonalR>;

  /// Start-up: solves the CARE for the terminal weight (allocates). Check terminal().ok.
  NmpcSolver(const NmpcParams& p, const RigidBodyParams& rb);

  int horizon() const noexcept override { return N; }
  void reset(double t0_s, const VecX& x0, const Reference& ref) noexcept override;
  void set_disturbance(const Disturbance& d) noexcept override {
    model_.df_W_N = d.df_W_N;
    model_.dtau_B_Nm = d.dtau_B_Nm;
  }
  void prepare(double t0_next_s, const Reference& ref) noexcept override;
  void linearise() noexcept override;
  NmpcInfo feedback(const VecX& x0) noexcept override;
  void set_clock(double (*now_us)(void* ctx) noexcept, void* ctx) noexcept override {
    deadline_.now_us = now_us;
    deadline_.ctx = ctx;
  }
  const VecX& x(int k) const noexcept override { return xs_[idx(k)]; }
  const VecU& u(int k) const noexcept override { return us_[idx(k)]; }
  double t0() const noexcept override { return t0_; }
  double dt() const noexcept override { return params_.dt_s; }

  const TerminalWeight& terminal() const noexcept { return terminal_; }
  const Qp& qp() const noexcept { return qp_; }
  const NodeReference& node_reference(int k) const noexcept { return nodes_[idx(k)]; }
  const ModelParams& model() const noexcept { return model_; }
  const NmpcParams& params() const noexcept { return params_; }

 private:
  static constexpr std::size_t idx(int k) noexcept { return static_cast<std::size_t>(k); }
  void evaluate_reference() noexcept;
  void envelope_stage(int k) noexcept;  // NG > 0: the envelope rows of stage k
  void make_wrench_consistent() noexcept;

  NmpcParams params_;
  ModelParams model_;
  TerminalWeight terminal_;
  VecH w_stage_;
  VecU w_input_;
  const Reference* ref_{nullptr};
  double t0_{0.0};
  qp::StageArray<VecX, N + 1> xs_;   // linearisation point / current solution
  qp::StageArray<VecU, N> us_;
  qp::StageArray<NodeReference, N + 1> nodes_;
  Qp qp_;
  QpSolution sol_;
  QpSolver ipm_;
  qp::QpDeadline deadline_;
  Rk4Workspace rk4_;
  Eigen::Matrix<double, kEnvelopeRows, 6> env_dx_, env_du_;  // envelope_stage() scratch
};

extern template class NmpcSolver<10>;
extern template class NmpcSolver<20>;
extern template class NmpcSolver<10, kEnvelopeRows>;
extern template class NmpcSolver<20, kEnvelopeRows>;

}  // namespace omav::nmpc
