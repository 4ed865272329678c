#include "core/nmpc/nmpc_controller.hpp"

#include <cmath>

namespace omav::nmpc {

namespace {

bool finite_input(const ControllerInput& in) noexcept {
  return std::isfinite(in.t_s) && in.x.packed().allFinite() && in.w_applied.stacked().allFinite() &&
         in.d_hat.df_W_N.allFinite() && in.d_hat.dtau_B_Nm.allFinite() && in.ref != nullptr;
}

template <int N, int NG>
std::unique_ptr<NmpcSolverBase> make_solver(const NmpcParams& p, const RigidBodyParams& b,
                                            bool& ok) {
  auto s = std::make_unique<NmpcSolver<N, NG>>(p, b);
  ok = !p.terminal_care || s->terminal().ok;
  return s;
}

}  // namespace

std::unique_ptr<NmpcController> NmpcController::create(const NmpcParams& p,
                                                       const RigidBodyParams& body) {
  std::unique_ptr<NmpcSolverBase> s;
  bool ok = false;
  const bool env = p.wrench_constraints == WrenchConstraints::kEnvelope;
  if (env && !p.envelope.valid()) return nullptr;
  if (p.horizon_steps == 20) {
    s = env ? make_solver<20, kEnvelopeRows>(p, body, ok) : make_solver<20, 0>(p, body, ok);
  } else if (p.horizon_steps == 10) {
    s = env ? make_solver<10, kEnvelopeRows>(p, body, ok) : make_solver<10, 0>(p, body, ok);
  }
  if (!s || !ok) return nullptr;
  return std::unique_ptr<NmpcController>(new NmpcController(p, std::move(s)));
}

void NmpcController::reset(const ControllerInput& in) noexcept {
  if (!finite_input(in)) return;
  ref_ = in.ref;
  // Forget the last output too: wrench_state() and write_output() read it (the actuator
  // lead), and after a new take-off it is the previous flight's, at another flight time.
  last_out_ = WrenchTrajectory{};
  last_f0_.setZero();
  last_u0_.setZero();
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

Wrench NmpcController::wrench_state(const ControllerInput& in) const noexcept {
  // With an actuator lead the applied command runs ahead of the prediction; the wrench state
  // of x0 is the prediction's (else the lead would accumulate every tick): w_applied minus
  // the command's offset from the last prediction at this time.
  if (params_.apply != ApplyMode::kInterpolate || params_.actuator_lead_s <= 0.0 ||
      !last_out_.valid)
    return in.w_applied;
  const Vec6 pred = last_f0_ + last_u0_ * (in.t_s - last_out_.t0_s);
  return Wrench::from_stacked(in.w_applied.stacked() - (last_out_.at(in.t_s).stacked() - pred));
}

void NmpcController::write_output(const ControllerInput& in, WrenchTrajectory& out) const noexcept {
  out.t0_s = in.t_s;
  out.segment_s = solver_->dt();
  if (params_.apply == ApplyMode::kInterpolate && params_.actuator_lead_s > 0.0 && last_out_.valid) {
    // Lead for a first-order actuator lag T: command c = f + T ḟ. To keep the command
    // continuous (a jump would be an unbounded tilt rate), start at the wrench being applied
    // and steer towards f_0 + T u_0 over one interval, with the rate kept inside eq. (14).
    const Vec6 c0 = in.w_applied.stacked();
    const Vec6 target = solver_->x(0).head<6>() + params_.actuator_lead_s * solver_->u(0);
    Vec6 rate = solver_->u(0) + (target - c0) / solver_->dt();
    Vec6 rmax;
    rmax << params_.fdot_max_B_N_s, params_.taudot_max_B_Nm_s;
    rate = rate.cwiseMax(-rmax).cwiseMin(rmax);
    // Keep the segment's end inside the wrench bounds (eq. 15); with c0 inside, the whole
    // linear segment is, and the rate only shrinks.
    Vec6 lo, hi;
    lo << params_.f_min_B_N, -params_.tau_max_B_Nm;
    hi << params_.f_max_B_N, params_.tau_max_B_Nm;
    const Vec6 end = (c0 + rate * solver_->dt()).cwiseMax(lo).cwiseMin(hi);
    out.w0 = Wrench::from_stacked(c0);
    out.wdot = (end - c0) / solver_->dt();
  } else if (params_.apply == ApplyMode::kInterpolate) {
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
  } else if (std::fabs(in.t_s - solver_->t0()) > 0.1 * solver_->dt()) {
    // prepare() was not called for this tick (or the tick is late by more than Δt/10):
    // prepare on the latency path. Smaller jitter is absorbed by the real-time iteration.
    solver_->prepare(in.t_s, *in.ref);
  }
  solver_->set_disturbance(in.d_hat);
  const VecX x0 = pack_state(wrench_state(in), in.x);
  info_ = solver_->feedback(x0);
  for (int i = 1; i < params_.sqp_iterations && info_.status == NmpcStatus::kOk; ++i) {
    solver_->linearise();
    info_ = solver_->feedback(x0);
  }
  write_output(in, out);
  last_f0_ = solver_->x(0).head<6>();
  last_u0_ = solver_->u(0);
  ControllerStatus st = ControllerStatus::kOk;
  switch (info_.status) {
    case NmpcStatus::kOk: break;
    case NmpcStatus::kQpNotConverged:
      ++n_not_converged_;
      st = ControllerStatus::kNotConverged;
      if (info_.qp.status == qp::QpStatus::kDeadline) {
        ++n_deadline_;
        st = ControllerStatus::kDeadline;
      }
      break;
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
