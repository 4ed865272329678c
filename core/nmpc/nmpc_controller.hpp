#pragma once
// omav::WrenchController adapter of the NMPC (issue 3, "Applying the result"):
//  compute()  = feedback phase on x0 = [w_applied, p, v, q, ω] (the wrench being applied is
//               the wrench state), disturbance parameters from d_hat; returns
//               WrenchTrajectory{t0, w0 = f_0, wdot = u_0, segment = Δt} (interpolate: the
//               prediction's wrench when it is due, f(t) = f_0 + u_0 (t − t_0)), or
//               {w0 = f_1, wdot = 0} (zoh, as the paper applied it);
//  prepare(t) = preparation phase for the next tick (off the latency path).
// On a solver failure the shifted previous solution is applied and the status says so.
// compute/prepare/reset are noexcept, never allocate, never block.
#include <memory>

#include "core/control/wrench_controller.hpp"
#include "core/nmpc/nmpc_solver.hpp"

namespace omav::nmpc {

class NmpcController final : public WrenchController {
 public:
  /// Start-up (allocates): builds the solver for params.horizon_steps (10 or 20).
  /// Returns null if N is not compiled, the terminal CARE failed, or
  /// params.wrench_constraints is kEnvelope without a valid params.envelope.
  static std::unique_ptr<NmpcController> create(const NmpcParams& params,
                                                const RigidBodyParams& body);

  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override;
  void prepare(double t_next_s) noexcept override;
  void reset(const ControllerInput& in) noexcept override;
  const char* name() const noexcept override { return "nmpc"; }

  const NmpcInfo& last_info() const noexcept { return info_; }
  const NmpcSolverBase& solver() const noexcept { return *solver_; }
  const NmpcParams& params() const noexcept { return params_; }
  /// Clock of the feedback deadline (params().qp_feedback_budget_us), see
  /// NmpcSolverBase::set_clock. Start-up only.
  void set_clock(double (*now_us)(void* ctx) noexcept, void* ctx) noexcept {
    solver_->set_clock(now_us, ctx);
  }
  /// Counters: solves that did not converge (ended early: iteration cap or time budget) /
  /// failed / had invalid input; deadline_count() ⊆ not_converged_count() are the solves the
  /// time budget ended.
  unsigned not_converged_count() const noexcept { return n_not_converged_; }
  unsigned failed_count() const noexcept { return n_failed_; }
  unsigned invalid_count() const noexcept { return n_invalid_; }
  unsigned deadline_count() const noexcept { return n_deadline_; }

 private:
  NmpcController(const NmpcParams& p, std::unique_ptr<NmpcSolverBase> s)
      : params_(p), solver_(std::move(s)) {}
  void write_output(const ControllerInput& in, WrenchTrajectory& out) const noexcept;
  Wrench wrench_state(const ControllerInput& in) const noexcept;

  NmpcParams params_;
  std::unique_ptr<NmpcSolverBase> solver_;
  const Reference* ref_{nullptr};
  bool initialised_{false};
  NmpcInfo info_;
  WrenchTrajectory last_out_;
  Vec6 last_f0_{Vec6::Zero()}, last_u0_{Vec6::Zero()};  // last prediction: f_0, u_0 at t0
  unsigned n_not_converged_{0}, n_failed_{0}, n_invalid_{0}, n_deadline_{0};
};

}  // namespace omav::nmpc
