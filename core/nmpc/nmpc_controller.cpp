#include "core/nmpc/nmpc_controller.hpp"

#include <cmath>

namespace omav::nmpc {

namespace {

bool finite_input(const ControllerInput& in) noexcept {
  return std::isfinite(in.t_s) && in.x.packed().allFinite() && in.w_applied.stacked().allFinite() &&
         in.d_hat.df_W_N.allFinite() && in.d_hat.dtau_B_Nm.allFinite() && in.ref != nullptr;
}

template <int N>
std::unique_ptr<NmpcSolverBase> make_solver(const NmpcParams& p, const RigidBodyParams& b,
                                            bool& ok) {
  auto s = std::make_unique<NmpcSolver<N>>(p, b);
  ok = !p.terminal_care || s->terminal().ok;
  return s;
}

}  // namespace

std::unique_ptr<NmpcController> NmpcController::create(const NmpcParams& p,
                                                       const RigidBodyParams& body) {
  std::unique_ptr<NmpcSolverBase> s;
  bool ok = false;
  if (p.horizon_steps == 20) s = make_solver<20>(p, body, ok);
  else if (p.horizon_steps == 10) s = make_solver<10>(p, body, ok);
  if (!s || !ok) return nullptr;
  return std::unique_ptr<NmpcController>(new NmpcController(p, std::move(s)));
}

void NmpcController::reset(const ControllerInput& in) noexcept {
  if (!finite_input(in)) return;
  ref_ = in.ref;
  solver_->set_disturbance(in.d_hat);
  const VecX x0 = pack_state(in.w_applied, in.x);
  solver_->reset(in.t_s, x0, *in.ref);
  // Converge the initial guess (start-up/failsafe path, not a control tick).
  for (int i = 0; i < 10; ++i) {
    const NmpcInfo info = solver_->feedback(x0);
    if (info.status != NmpcStatus::kOk && info.status != NmpcStatus::kQpNotConverged) break;
    solver_->linearise();
    if (info.step_norm < 1e-8) break;
  }
  initialised_ = true;
}

void NmpcController::write_output(double t_s, WrenchTrajectory& out) const noexcept {
  out.t0_s = t_s;
  out.segment_s = solver_->dt();
  if (params_.apply == ApplyMode::kInterpolate) {
    out.w0 = Wrench::from_stacked(solver_->x(0).head<6>());
    out.wdot = solver_->u(0);
  } else {
    out.w0 = Wrench::from_stacked(solver_->x(1).head<6>());
    out.wdot.setZero();
  }
  out.valid = out.w0.stacked().allFinite() && out.wdot.allFinite();
}

ControllerStatus NmpcController::compute(const ControllerInput& in, WrenchTrajectory& out) noexcept {
  if (!finite_input(in)) {
    ++n_invalid_;
    info_.status = NmpcStatus::kInvalidInput;
    out = last_out_;  // hold the last valid command
    return ControllerStatus::kInvalidInput;
  }
  if (!initialised_ || in.ref != ref_) {
    reset(in);
  } else if (std::fabs(in.t_s - solver_->t0()) > 1e-9) {
    solver_->prepare(in.t_s, *in.ref);  // prepare() was not called for this tick
  }
  solver_->set_disturbance(in.d_hat);
  const VecX x0 = pack_state(in.w_applied, in.x);
  info_ = solver_->feedback(x0);
  for (int i = 1; i < params_.sqp_iterations && info_.status == NmpcStatus::kOk; ++i) {
    solver_->linearise();
    info_ = solver_->feedback(x0);
  }
  write_output(in.t_s, out);
  ControllerStatus st = ControllerStatus::kOk;
  switch (info_.status) {
    case NmpcStatus::kOk: break;
    case NmpcStatus::kQpNotConverged: ++n_not_converged_; st = ControllerStatus::kNotConverged; break;
    case NmpcStatus::kQpFailed: ++n_failed_; st = ControllerStatus::kFailed; break;
    case NmpcStatus::kInvalidInput: ++n_invalid_; st = ControllerStatus::kInvalidInput; break;
  }
  if (!out.valid) {  // never NaN out: hold the last valid command
    out = last_out_;
    return ControllerStatus::kFailed;
  }
  last_out_ = out;
  return st;
}

void NmpcController::prepare(double t_next_s) noexcept {
  if (!initialised_ || ref_ == nullptr || !std::isfinite(t_next_s)) return;
  solver_->prepare(t_next_s, *ref_);
}

}  // namespace omav::nmpc
