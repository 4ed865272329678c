#include "app/flight/control_task.hpp"

#include <cmath>

#include "hal/time_base.hpp"

namespace omav::flight {

bool state_is_finite(const RigidBodyState& x) noexcept {
  return x.p_W_m.allFinite() && x.v_B_m_s.allFinite() && x.q_WB.coeffs().allFinite() &&
         x.w_B_rad_s.allFinite() && std::abs(x.q_WB.norm() - 1.0) < 1e-3;
}

ControlTickResult ControlTask::step(std::int64_t now_ns, const Disturbance& d_hat,
                                    WrenchTrajectory& traj) noexcept {
  ControlTickResult r;
  ++n_.ticks;
  hal::StateMeasurement m;
  if (!state_.read_latest(m)) {
    ++n_.no_state;
    r.status = ControllerStatus::kInvalidInput;
    return r;
  }
  if (!m.valid || !state_is_finite(m.x)) {
    ++n_.invalid_state;
    r.status = ControllerStatus::kInvalidInput;
    return r;
  }
  if (classify_age(now_ns, m.stamp_ns, p_.age) != SampleAge::kFresh) {
    ++n_.stale_state;
    r.status = ControllerStatus::kInvalidInput;
    return r;
  }
  last_ = m;
  r.state_ok = true;

  // The plan starts where its x0 was measured: at the sample's stamp (= now in lock-step; in
  // real time up to one allocation period earlier), so the allocation, which applies the
  // wrench due at its own tick, never treats an older state as the current one.
  const double t_s = hal::flight_time_s(m.stamp_ns, origin_ns_);
  ControllerInput in;
  in.t_s = t_s;
  in.x = m.x;
  in.x.q_WB.normalize();
  in.w_applied = traj.valid ? traj.at(t_s) : hover_wrench(p_.model, in.x.q_WB);
  in.d_hat = d_hat;
  in.ref = &ref_;
  if (needs_reset_) {
    ctrl_->reset(in);
    needs_reset_ = false;
  }

  const std::int64_t t0 = stopwatch_ ? stopwatch_->now_ns() : 0;
  WrenchTrajectory next;
  r.status = ctrl_->compute(in, next);
  const std::int64_t t1 = stopwatch_ ? stopwatch_->now_ns() : 0;
  r.compute_s = hal::ns_to_s(t1 - t0);
  const bool usable = next.valid && next.w0.stacked().allFinite() && next.wdot.allFinite() &&
                      (r.status == ControllerStatus::kOk || r.status == ControllerStatus::kNotConverged ||
                       r.status == ControllerStatus::kDeadline || r.status == ControllerStatus::kFailed);
  if (usable) {
    traj = next;
  } else {
    ++n_.unusable_outputs;
  }
  if (r.status != ControllerStatus::kOk) ++n_.controller_errors;
  if (r.status == ControllerStatus::kNotConverged || r.status == ControllerStatus::kDeadline)
    ++n_.not_converged;
  if (r.status == ControllerStatus::kDeadline) ++n_.deadline_exits;
  r.planned = usable;
  prepare_t_s_ = t_s + p_.period_s;
  prepare_pending_ = true;
  return r;
}

double ControlTask::prepare() noexcept {
  if (!prepare_pending_) return 0.0;
  prepare_pending_ = false;
  const std::int64_t t0 = stopwatch_ ? stopwatch_->now_ns() : 0;
  ctrl_->prepare(prepare_t_s_);
  return hal::ns_to_s((stopwatch_ ? stopwatch_->now_ns() : 0) - t0);
}

}  // namespace omav::flight
