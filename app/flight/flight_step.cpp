#include "app/flight/flight_step.hpp"

#include <cmath>

#include "hal/time_base.hpp"

namespace omav::flight {

namespace {
std::int64_t to_ns(double s) noexcept { return hal::s_to_ns(s); }

ControlTaskParams control_params(const FlightStepParams& p, const StateAgeRule& age) noexcept {
  ControlTaskParams c;
  c.period_s = p.control_period_s;
  c.age = age;
  c.model = p.model;
  return c;
}

StateAgeRule make_age_rule(const FlightStepParams& p) noexcept {
  StateAgeRule r;
  r.stale_after_ns = p.failsafe.stale_state_periods * to_ns(p.control_period_s);
  r.future_tolerance_ns = to_ns(p.allocation_period_s);
  return r;
}

std::int64_t floor_to(std::int64_t t, std::int64_t grid) noexcept {
  if (grid <= 0) return t;
  const std::int64_t m = ((t % grid) + grid) % grid;
  return t - m;
}
}  // namespace

FlightStep::FlightStep(const FlightStepParams& p, const FlightParts& parts) noexcept
    : p_(p),
      parts_(parts),
      age_(make_age_rule(p)),
      control_period_ns_(to_ns(p.control_period_s)),
      max_sample_gap_ns_(p.max_sample_gap_periods * to_ns(p.allocation_period_s)),
      guarded_(*parts.output),
      alloc_task_(*parts.allocator, guarded_, p.allocation_period_s),
      fsm_(p.failsafe),
      mode_(p.modes, p.model, parts.slots),
      control_(*parts.controller, ctrl_ref_, est_input_, control_params(p, age_), parts.stopwatch) {
  const double ticks_per_s = 1.0 / p.allocation_period_s;
  prearm_window_.set_length(static_cast<int>(std::lround(p.modes.prearm.window_s * ticks_per_s)));
  degraded_window_.set_length(static_cast<int>(std::lround(p.modes.degraded.window_s * ticks_per_s)));
}

// ---- allocation half ---------------------------------------------------------------------------

void FlightStep::observe(std::int64_t now_ns, const hal::StateMeasurement& m) noexcept {
  const bool fresh_seq = !have_raw_ || m.seq != raw_.seq;
  raw_ = m;
  have_raw_ = true;
  raw_ok_ = m.valid && state_is_finite(m.x);
  if (raw_ok_) last_good_q_ = m.x.q_WB.normalized();
  if (!fresh_seq) return;
  ++st_.samples_new;
  ++tick_new_;

  bool accept = raw_ok_;
  if (!raw_ok_) {
    ++st_.withheld_invalid;
  } else {
    const SampleAge age = classify_age(now_ns, m.stamp_ns, age_);
    if (age == SampleAge::kStale) {
      accept = false;
      ++st_.withheld_stale;
    } else if (age == SampleAge::kFuture) {
      accept = false;
      ++st_.withheld_future;
    } else if (flying_ && parts_.observer != nullptr && !mode_.ground_contact()) {
      // Before take-off (a vehicle on the ground, zero command: fusing would "explain" the
      // weight with a disturbance), in ground contact while landing (the same: the ground's
      // reaction is no disturbance to learn; the estimate is kept, the next sample after the
      // contact resyncs) and without an observer every fresh valid sample goes on.
      DisturbanceObserver& obs = *parts_.observer;
      if (!observer_ready_) {
        obs.reset(m.x);
        ekf_t_ns_ = m.stamp_ns;
        observer_ready_ = true;
      } else {
        // The EKF's time follows the samples: predict with the wrench achieved since the last
        // sample up to this one's stamp (eq. 18), then fuse it (eq. 19). After a gap (a frozen
        // CPU, a dropped link) the prediction across it is not trusted (no actuator dynamics
        // in the filter, commands were held): the sample is taken as it is (resync), the
        // disturbance estimate kept. The controllers get the sample if its pose passed (a
        // twist rejected alone is the filter's model mismatch, see pose_accepted()).
        const std::int64_t gap = hal::saturating_sub(m.stamp_ns, ekf_t_ns_);
        if (gap > max_sample_gap_ns_) {
          accept = obs.resync(m.x);
        } else {
          if (gap > 0) obs.predict(ekf_wrench_, hal::ns_to_s(gap));
          obs.update_with_age(m.x, hal::ns_to_s(hal::saturating_sub(now_ns, m.stamp_ns)));
          accept = obs.pose_accepted();
        }
        if (m.stamp_ns > ekf_t_ns_) ekf_t_ns_ = m.stamp_ns;
      }
      if (!accept) ++st_.withheld_gate;
    }
  }
  if (accept) {
    gated_ = m;
    have_gated_ = true;
  } else {
    ++st_.samples_withheld;
    ++tick_withheld_;
  }
}

Disturbance FlightStep::d_hat() const noexcept {
  return (parts_.observer != nullptr && observer_ready_) ? parts_.observer->estimate() : Disturbance{};
}

StateEstimate FlightStep::estimate() const noexcept {
  StateEstimate e;
  e.m = gated_;
  e.has_state = have_gated_;
  e.d_hat = d_hat();
  e.flying = flying_;
  e.takeoff_ns = takeoff_ns_;
  e.flight = flight_;
  e.ref = mode_.reference();
  return e;
}

std::int32_t FlightStep::control_bad_streak(std::int64_t now_ns) const noexcept {
  if (!flying_) return 0;
  // A silent control half counts as unhealthy too: one bad cycle per period it missed.
  const bool ours = have_traj_ && traj_in_.flight == flight_;
  const std::int64_t since = ours ? traj_in_.published_ns : takeoff_ns_;
  const auto silent = static_cast<std::int32_t>(hal::saturating_sub(now_ns, since) / control_period_ns_) - 1;
  const std::int32_t bad = ours ? traj_in_.bad_streak : 0;
  return silent > bad ? silent : bad;
}

void FlightStep::take_off(std::int64_t now_ns) noexcept {
  // Flight time 0 is the next allocation tick (floored to a simulated world's sample grid):
  // the control half, told at this tick, has its first plan ready by then in lock-step.
  takeoff_ns_ = floor_to(now_ns + to_ns(p_.allocation_period_s), p_.takeoff_grid_ns);
  flying_ = true;
  ++flight_;
  degraded_window_.clear();
  // The observer starts from the state the vehicle takes off in and predicts with this
  // tick's wrench from the take-off instant on.
  observer_ready_ = false;
  if (parts_.observer != nullptr && have_gated_) {
    parts_.observer->reset(gated_.x);
    ekf_t_ns_ = takeoff_ns_;
    observer_ready_ = true;
  }
}

AllocationTickResult FlightStep::output(ControlSource src, std::int64_t now_ns, double t_flight) noexcept {
  switch (src) {
    case ControlSource::kNmpc:
      ++st_.nmpc_ticks;
      st_.last_nmpc_ns = now_ns;
      if (have_traj_ && traj_in_.flight == flight_ && traj_in_.traj.valid)
        return alloc_task_.step(now_ns, t_flight, traj_in_.traj, true);
      // Just taken off, no plan yet: hold the vehicle as it is.
      return alloc_task_.step_wrench(now_ns, hover_wrench(p_.model, last_good_q_), Vec6::Zero(), true);
    case ControlSource::kPd: {
      ++st_.pd_ticks;
      ControllerInput ci;
      ci.t_s = t_flight;
      ci.x = have_gated_ ? gated_.x : raw_.x;
      ci.x.q_WB.normalize();
      ci.w_applied = last_w_cmd_;
      ci.d_hat = d_hat();
      ci.ref = &mode_.reference();
      WrenchTrajectory pd;
      parts_.pd->compute(ci, pd);
      return alloc_task_.step_wrench(now_ns, pd.w0, Vec6::Zero(), true);
    }
    case ControlSource::kHoverHold:
      ++st_.hold_ticks;
      return alloc_task_.step_wrench(now_ns, hover_wrench(p_.model, last_good_q_), Vec6::Zero(), true);
    case ControlSource::kIdle:
      ++st_.idle_ticks;
      return alloc_task_.step_idle(now_ns);
    case ControlSource::kZero:
      break;
  }
  ++st_.zero_ticks;
  return alloc_task_.step(now_ns, t_flight, traj_in_.traj, false);
}

void FlightStep::fill_log(double t_flight, const AllocationTickResult& r, LogSample& s) const noexcept {
  s.t_s = t_flight;
  const ReferencePoint rp = mode_.reference().evaluate(t_flight);
  s.p_ref_W_m = rp.p_W_m;
  s.euler_ref_rad = euler_zyx(rp.q_WB);
  s.q_ref_WB = rp.q_WB;
  s.v_ref_W_m_s = rp.v_W_m_s;
  s.w_ref_B_rad_s = rp.w_B_rad_s;
  const RigidBodyState& x = raw_.x;  // the newest sample received (a shell may apply truth)
  s.p_W_m = x.p_W_m;
  s.euler_rad = euler_zyx(x.q_WB);
  s.q_WB = x.q_WB;
  s.v_W_m_s = x.v_W_m_s();
  s.w_B_rad_s = x.w_B_rad_s;
  s.wrench_cmd = r.w_cmd.stacked();
  s.wrench_rate_cmd = r.wdot_applied;
  s.disturbance_hat = stacked(d_hat());
  s.rotor_speed_rad_s = r.cmd.rotor_speed_rad_s;
  s.tilt_cmd_rad = r.cmd.tilt_rad;
  s.tilt_rate_eq8_rad_s = r.alloc.tilt_rate_rad_s;
  s.tilt_cmd_rate_rad_s = r.tilt_step_rate_rad_s;
  s.saturated = r.alloc.saturated;
  s.rotor_power_W = r.alloc.rotor_power_W;
  s.controller_status =
      (have_traj_ && traj_in_.flight == flight_) ? static_cast<std::uint8_t>(traj_in_.status) : 0;
  s.mode = static_cast<std::uint8_t>(mode_.mode());
}

std::uint32_t FlightStep::prearm_failures(std::int64_t read_ns, const AllocationInput& in) const noexcept {
  const ModeParams& mp = p_.modes;
  std::uint32_t f = 0;
  const bool fresh = have_gated_ && raw_ok_ && classify_age(read_ns, gated_.stamp_ns, age_) == SampleAge::kFresh;
  if (!fresh) f |= kPrearmNoState;
  const double window_s = prearm_window_.length() * p_.allocation_period_s;
  if (!prearm_window_.full() || prearm_window_.withheld() > 0 ||
      prearm_window_.new_samples() < mp.prearm.min_sample_rate_hz * window_s)
    f |= kPrearmStateStream;
  if (guarded_.error_streak() > 0 || !in.actuators_answering) f |= kPrearmActuators;
  if (parts_.reference != nullptr && !reference_point_valid(parts_.reference->evaluate(0.0))) f |= kPrearmReference;
  // At rest over the whole window, not just in the newest sample: an arm in the first ~10 ms
  // of the fall after a kill would otherwise pass (|v| still below the limit at 1 m height).
  if (have_gated_ && rest_ticks_ < prearm_window_.length()) f |= kPrearmNotAtRest;
  if (in.shutdown) f |= kPrearmSupervisor;
  return f;
}

bool FlightStep::state_degraded() const noexcept {
  // Judged once the window (cleared at take-off) holds enough samples to say so.
  const std::uint32_t n = degraded_window_.new_samples();
  return n >= kDegradedMinSamples && degraded_window_.withheld() > p_.modes.degraded.max_withheld_fraction * n;
}

AllocationOutput FlightStep::allocate(std::int64_t now_ns, const AllocationInput& in) noexcept {
  const std::int64_t read_ns = in.read_ns == INT64_MIN ? now_ns : in.read_ns;
  if (in.sample != nullptr) observe(read_ns, *in.sample);
  if (in.trajectory != nullptr) {
    traj_in_ = *in.trajectory;
    have_traj_ = true;
    ctrl_ack_gen_ = traj_in_.ref_gen;
    ctrl_ack_slot_ = traj_in_.ref_slot;
  }
  prearm_window_.push(tick_new_, tick_withheld_);
  const PrearmParams& pa = p_.modes.prearm;
  // Ticks since the newest accepted sample last moved (no sample yet: no motion seen).
  const bool at_rest = !have_gated_ || (state_is_finite(gated_.x) && gated_.x.v_W_m_s().norm() <= pa.max_speed_m_s &&
                                        gated_.x.w_B_rad_s.norm() <= pa.max_rate_rad_s);
  rest_ticks_ = !at_rest ? 0 : (rest_ticks_ < prearm_window_.length() ? rest_ticks_ + 1 : rest_ticks_);
  degraded_window_.push(flying_ ? tick_new_ : 0, flying_ ? tick_withheld_ : 0);
  tick_new_ = tick_withheld_ = 0;

  FailsafeInputs fi;
  fi.t_s = hal::ns_to_s(now_ns);
  fi.command = in.command;
  fi.shutdown = in.shutdown;
  fi.state_received = have_raw_;
  fi.state_age = have_gated_ ? classify_age(read_ns, gated_.stamp_ns, age_) : SampleAge::kStale;
  fi.state_valid = have_raw_ && raw_ok_;
  fi.nmpc_bad_streak = control_bad_streak(now_ns);
  fi.actuator_error_streak = guarded_.error_streak();
  fi.output_invalid = guarded_.last_invalid();
  AllocationOutput out;

  // The flight modes: the operator's command (or the shell's), pre-arm, touchdown.
  ModeInputs mi;
  mi.t_s = flying_ ? hal::flight_time_s(now_ns, takeoff_ns_) : 0.0;
  mi.flying = flying_;
  mi.takeoff_ns = takeoff_ns_;
  mi.supervisor = fsm_.mode();
  mi.reason = fsm_.reason();
  mi.state_usable = have_gated_ && fi.state_age == SampleAge::kFresh;  // what the controllers fly on
  mi.x = have_gated_ ? &gated_.x : nullptr;
  mi.prearm_failures = prearm_failures(read_ns, in);
  mi.state_degraded = flying_ && state_degraded();
  Command cmd = in.command;
  if (cmd == Command::kTrack && parts_.reference != nullptr) cmd = mode_.fly_scenario(*parts_.reference, mi);
  const Command mode_cmd = mode_.command(in.op, mi, in.op != nullptr ? &out.reply : nullptr);
  out.replied = in.op != nullptr;
  if (mode_cmd == Command::kDisarm || cmd == Command::kNone) cmd = mode_cmd == Command::kNone ? cmd : mode_cmd;
  fi.command = cmd;

  out.source = fsm_.step(fi);
  if (out.source == ControlSource::kNmpc && !flying_) {
    take_off(now_ns);
    out.took_off = true;
  }
  if (fsm_.mode() == FlightMode::kDisarmed && flying_) {  // the flight ended
    flying_ = false;
    observer_ready_ = false;
  }
  const double t_flight = flying_ ? hal::flight_time_s(now_ns, takeoff_ns_) : 0.0;
  mi.t_s = t_flight;
  mi.flying = flying_;
  mode_.update(mi, fsm_.mode(), fsm_.reason());
  // Trajectory slots the halves may still read: the current reference's, and every one used
  // since the control half last acknowledged the current generation.
  const ModeReference& ref = mode_.reference();
  if (ref.generation() != ref_gen_seen_) {
    ref_gen_seen_ = ref.generation();
    pending_slots_ |= slot_bit(ref.slot());
  }
  if (ctrl_ack_gen_ == ref.generation()) pending_slots_ = slot_bit(ref.slot());

  out.tick = output(out.source, now_ns, t_flight);
  const AllocationTickResult& r = out.tick;
  if (out.source == ControlSource::kNmpc && have_traj_ && traj_in_.flight == flight_ && traj_in_.traj.valid &&
      traj_in_.x0_stamp_ns >= 0 && traj_in_.x0_stamp_ns != applied_x0_stamp_ns_) {
    applied_x0_stamp_ns_ = traj_in_.x0_stamp_ns;
    out.plan_x0_stamp_ns = traj_in_.x0_stamp_ns;
  }
  // The EKF predicts with the wrench the allocation achieves from now on (observe()).
  if (r.alloc.wrench_achieved.stacked().allFinite()) ekf_wrench_ = r.alloc.wrench_achieved;
  last_w_cmd_ = r.w_cmd;
  if (!command_is_finite(guarded_.last_sent())) ++st_.nan_commands_to_hal;

  if (flying_ && t_flight >= 0.0) {  // log.csv starts at take-off
    fill_log(t_flight, r, out.log);
    out.log_valid = true;
  }

  st_.now_ns = now_ns;
  st_.mode = fsm_.mode();
  st_.source = out.source;
  st_.reason = fsm_.reason();
  st_.transitions = fsm_.transitions();
  st_.recoveries = fsm_.recoveries();
  st_.rejected_commands = fsm_.rejected_commands();
  st_.flying = flying_;
  st_.takeoff_ns = takeoff_ns_;
  st_.flight = flight_;
  st_.nmpc_bad_streak = fi.nmpc_bad_streak;
  st_.flight_mode = mode_.mode();
  st_.mode_cause = mode_.cause();
  st_.reference = ref.kind();
  st_.mode_changes = mode_.mode_changes();
  st_.prearm_failures = mi.prearm_failures;
  st_.commands_accepted = mode_.accepted();
  st_.commands_refused = mode_.refused();
  st_.plan_evaluations = mode_.last_plan_evaluations();
  st_.slots_in_use = pending_slots_ | slot_bit(ref.slot()) | slot_bit(ctrl_ack_slot_);
  st_.state_degraded = mi.state_degraded;
  st_.blocked_commands = guarded_.blocked();
  st_.output_errors = guarded_.errors();
  if (parts_.observer != nullptr) st_.observer = parts_.observer->health();
  st_.allocation = alloc_task_.counters();
  out.status = st_;
  return out;
}

// ---- control half --------------------------------------------------------------------------

ControlOutput FlightStep::control(std::int64_t now_ns, const StateEstimate& est, const ControlTiming& timing) noexcept {
  ControlOutput out;
  cst_.now_ns = now_ns;
  if (timing.missed) ++cst_.missed;
  if (!est.flying) {
    // On the ground: nothing to plan. The first plan of a flight is computed at the first
    // control tick after take-off (the allocation holds the hover wrench until then).
    ctrl_streak_ = 0;
    out.msg.published_ns = now_ns;
    out.msg.flight = 0;
  } else {
    if (est.flight != ctrl_flight_) {
      // A new take-off: forget the warm start and the previous flight's trajectory.
      ctrl_flight_ = est.flight;
      control_.set_controller(control_.controller());
      control_.set_time_origin(est.takeoff_ns);
      ctrl_traj_ = WrenchTrajectory{};
      ctrl_streak_ = 0;
      ctrl_x0_stamp_ns_ = -1;
    }
    est_input_.set(est);
    ctrl_ref_ = est.ref;
    out.tick = control_.step(now_ns, est.d_hat, ctrl_traj_);
    const ControllerStatus s = out.tick.status;
    // A refused input (stale, future-stamped, invalid) counts as a bad cycle like a failed
    // solve: the allocation must not keep applying an old plan on the strength of it.
    const bool refused = !out.tick.state_ok;
    const bool failed = refused || s == ControllerStatus::kFailed || s == ControllerStatus::kInvalidInput;
    const bool overran = parts_.stopwatch != nullptr && parts_.stopwatch->now_ns() > timing.deadline_ns;
    if (refused) ++cst_.refused_inputs;
    if (overran) ++cst_.overruns;
    ctrl_streak_ = (timing.missed || overran || failed) ? ctrl_streak_ + 1 : 0;
    out.msg.traj = ctrl_traj_;
    out.msg.status = s;
    out.msg.published_ns = now_ns;
    out.msg.flight = ctrl_flight_;
    if (out.tick.planned) ctrl_x0_stamp_ns_ = control_.last_state().stamp_ns;
    out.msg.x0_stamp_ns = ctrl_x0_stamp_ns_;
    cst_.last_status = s;
  }
  out.msg.ref_gen = est.ref.generation();
  out.msg.ref_slot = est.ref.slot();
  out.msg.bad_streak = ctrl_streak_;
  out.msg.tick = control_.counters().ticks;
  cst_.bad_streak = ctrl_streak_;
  cst_.counters = control_.counters();
  out.status = cst_;
  return out;
}

}  // namespace omav::flight
