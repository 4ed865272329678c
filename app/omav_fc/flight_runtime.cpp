#include "app/omav_fc/flight_runtime.hpp"

#include <chrono>
#include <cmath>

#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/signals.hpp"

namespace omav::fc {

using runtime::Command;
using runtime::ControlSource;
using runtime::FlightMode;

namespace {
std::int64_t period_ns(double hz) { return static_cast<std::int64_t>(1e9 / hz + 0.5); }

flight::ControlTaskParams control_params(const FlightSetup& s) {
  flight::ControlTaskParams p;
  p.period_s = 1.0 / s.rt.nmpc_rate_hz;
  p.max_state_age_s = s.rt.failsafe.stale_state_periods * p.period_s;
  p.model = s.model;
  return p;
}

Vec6 stacked(const Disturbance& d) {
  Vec6 v;
  v << d.df_W_N, d.dtau_B_Nm;
  return v;
}
}  // namespace

FlightRuntime::FlightRuntime(const FlightSetup& s)
    : s_(s),
      log_(s.log),
      est_input_(est_),
      control_(*s.controller, *s.reference, est_input_, control_params(s)),
      guarded_(*s.actuator_output),
      alloc_task_(*s.allocator, guarded_, 1.0 / s.rt.allocation_rate_hz),
      fsm_(s.rt.failsafe, 1.0 / s.rt.nmpc_rate_hz),
      // Samples come every allocation period; more than 4 periods without one is a gap.
      max_sample_gap_ns_(4 * period_ns(s.rt.allocation_rate_hz)) {
  nmpc.health.name = "nmpc";
  nmpc.health.period_ns = period_ns(s.rt.nmpc_rate_hz);
  nmpc.slot.name = "nmpc";
  alloc.health.name = "alloc";
  alloc.health.period_ns = period_ns(s.rt.allocation_rate_hz);
  alloc.slot.name = "alloc";
  simt.health.name = "sim";
  simt.health.period_ns = period_ns(s.rt.sim_rate_hz);
  simt.slot.name = "sim";
}

FlightRuntime::~FlightRuntime() {
  if (n_threads_ > 0) stop(0.0);
}

double FlightRuntime::now_s() const noexcept {
  return static_cast<double>(runtime::monotonic_ns() - t0_ns_) * 1e-9;
}

void FlightRuntime::thread_main(ThreadInfo& ti, const runtime::ThreadRtParams& p, int which) {
  ti.rt_report = runtime::setup_this_thread(ti.health.name, p);
  runtime::rt_monitor::attach_this_thread(&ti.slot);
  ready_.fetch_add(1, std::memory_order_acq_rel);
  std::int64_t start = 0;
  while ((start = start_ns_.load(std::memory_order_acquire)) == 0) runtime::sleep_until_ns(runtime::monotonic_ns() + 1000000);
  start += p.phase_ns;
  runtime::PeriodicLoop loop(ti.health);
  switch (which) {
    case 0: loop.run(stop_, [this](const runtime::Tick& t) noexcept { sim_tick(t); }, start); break;
    case 1: loop.run(stop_, [this](const runtime::Tick& t) noexcept { alloc_tick(t); }, start); break;
    default: loop.run(stop_, [this](const runtime::Tick& t) noexcept { nmpc_tick(t); }, start); break;
  }
  runtime::rt_monitor::attach_this_thread(nullptr);
}

void FlightRuntime::start(double warmup_s) {
  n_threads_ = 0;
  if (s_.sim) threads_[n_threads_++] = std::thread([this] { thread_main(simt, s_.rt.sim, 0); });
  threads_[n_threads_++] = std::thread([this] { thread_main(alloc, s_.rt.allocation, 1); });
  threads_[n_threads_++] = std::thread([this] { thread_main(nmpc, s_.rt.nmpc, 2); });
  while (ready_.load(std::memory_order_acquire) < n_threads_)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // Common start on a 10 ms boundary 20 ms from now; the runtime time base starts there.
  const std::int64_t now = runtime::monotonic_ns();
  const std::int64_t start = (now / 10000000 + 3) * 10000000;
  t0_ns_ = start;
  start_ns_.store(start, std::memory_order_release);
  std::this_thread::sleep_for(std::chrono::duration<double>(warmup_s + 0.03));
}

bool FlightRuntime::arm(double timeout_s) {
  runtime::rt_monitor::arm();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  command(Command::kArm);
  while (mode.load() != static_cast<std::uint8_t>(FlightMode::kArmed)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (cmd_.load() == 0 && mode.load() == static_cast<std::uint8_t>(FlightMode::kDisarmed))
      command(Command::kArm);  // rejected (no state yet): ask again
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  command(Command::kTrack);
  while (mode.load() != static_cast<std::uint8_t>(FlightMode::kTracking)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void FlightRuntime::stop(double hold_zero_s) {
  if (n_threads_ == 0) return;
  command(Command::kDisarm);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (mode.load() != static_cast<std::uint8_t>(FlightMode::kDisarmed) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::duration<double>(hold_zero_s));  // zeros go out
  runtime::rt_monitor::disarm();
  stop_.store(true, std::memory_order_release);
  for (int i = 0; i < n_threads_; ++i)
    if (threads_[i].joinable()) threads_[i].join();
  n_threads_ = 0;
}

// ---- sim thread (1 kHz): the world, stepped against the wall clock -----------------------
void FlightRuntime::sim_tick(const runtime::Tick& t) noexcept {
  s_.sim->advance_to_rt(tick_time_ns(t));
}

// ---- NMPC thread (100 Hz) ------------------------------------------------------------------
void FlightRuntime::nmpc_tick(const runtime::Tick& t) noexcept {
  const std::int64_t now = tick_time_ns(t);
  // At take-off, forget what was computed against the frozen pre-flight world: reset the
  // controller's warm start and start from the hover wrench (as omav_sim starts).
  if (!nmpc_flying_ && takeoff_s.load(std::memory_order_relaxed) >= 0.0) {
    nmpc_flying_ = true;
    control_.set_controller(control_.controller());
    nmpc_traj_ = WrenchTrajectory{};
  }
  est_.update();
  const Disturbance d_hat = est_.front().d_hat;
  const flight::ControlTickResult r = control_.step(now, d_hat, nmpc_traj_);
  const bool missed = t.index > 0 && t.index - nmpc_last_index_ > 1;
  nmpc_last_index_ = t.index;
  const bool overran = runtime::monotonic_ns() > t.release_ns + nmpc.health.period_ns;
  const bool failed = r.state_ok && (r.status == ControllerStatus::kFailed ||
                                     r.status == ControllerStatus::kInvalidInput);
  nmpc_streak_ = (missed || overran || failed) ? nmpc_streak_ + 1 : 0;
  nmpc_bad_streak.store(nmpc_streak_, std::memory_order_relaxed);
  TrajectoryMsg& m = traj_.back();
  m.traj = nmpc_traj_;
  m.status = r.status;
  m.bad_streak = nmpc_streak_;
  m.tick = t.index;
  m.published_ns = now;
  traj_.publish();
}

// ---- allocation/output thread (200 Hz): EKF, failsafe, allocation, HAL write ---------------
void FlightRuntime::alloc_tick(const runtime::Tick& t) noexcept {
  const std::int64_t now = tick_time_ns(t);
  const double t_s = static_cast<double>(now) * 1e-9;

  // 1. State from the HAL: a new sample goes to the EKF (age-checked, chi-square gated) and,
  // if its pose was accepted, on to the NMPC (and the PD failsafe). Before take-off (frozen
  // world, zero command: fusing would "explain" the hover with a disturbance), after a
  // disarm, and without an observer, every valid sample is forwarded.
  const bool flying = takeoff_s.load(std::memory_order_relaxed) >= 0.0 && fsm_.mode() != FlightMode::kDisarmed;
  hal::StateMeasurement m;
  if (s_.state_input->read_latest(m)) {
    const bool fresh_seq = !have_seq_ || m.seq != last_seq_;
    last_seq_ = m.seq;
    have_seq_ = true;
    last_meas_ = m;
    have_meas_ = true;
    const bool ok = m.valid && flight::state_is_finite(m.x);
    if (ok) last_good_q_ = m.x.q_WB.normalized();
    if (fresh_seq) {
      samples_new.fetch_add(1, std::memory_order_relaxed);
      bool accept = ok;
      if (ok && flying && s_.observer) {
        if (!observer_ready_) {
          s_.observer->reset(m.x);
          ekf_t_ns_ = m.stamp_ns;
          observer_ready_ = true;
        } else {
          // The EKF's time follows the samples: predict with the wrench achieved since the
          // last sample up to this one's stamp, then fuse it. After a gap (a frozen CPU, a
          // dropped link: longer than max_sample_gap_ns_) the prediction across it is not
          // trusted (no actuator dynamics in the filter, the commands were held): the sample
          // is taken as it is (resync), the disturbance estimate kept.
          const std::int64_t gap = m.stamp_ns - ekf_t_ns_;
          // The controllers get the sample if its pose passed (pose_accepted(): a pose outlier
          // is a bad sample; a twist rejected alone is the filter's model mismatch).
          if (gap > max_sample_gap_ns_) {
            accept = s_.observer->resync(m.x);
          } else {
            if (gap > 0) s_.observer->predict(ekf_wrench_, static_cast<double>(gap) * 1e-9);
            s_.observer->update_with_age(m.x, static_cast<double>(now - m.stamp_ns) * 1e-9);
            accept = s_.observer->pose_accepted();
          }
          if (m.stamp_ns > ekf_t_ns_) ekf_t_ns_ = m.stamp_ns;
        }
      }
      if (accept) {
        gated_meas_ = m;
        have_gated_ = true;
      } else {
        samples_withheld.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
  if (s_.observer) {
    const ObserverHealth h = s_.observer->health();
    observer_accepted.store(h.accepted, std::memory_order_relaxed);
    observer_rejected.store(h.rejected, std::memory_order_relaxed);
    observer_late.store(h.late, std::memory_order_relaxed);
    observer_resyncs.store(h.resyncs, std::memory_order_relaxed);
  }
  StateEstimate& e = est_.back();
  e.m = gated_meas_;
  e.has_state = have_gated_;
  e.d_hat = (s_.observer && observer_ready_) ? s_.observer->estimate() : Disturbance{};
  const Disturbance d_hat = e.d_hat;
  est_.publish();

  // 2. The NMPC's newest trajectory and health (a silent NMPC counts as unhealthy too).
  if (traj_.read(traj_in_)) have_traj_ = true;
  std::int32_t bad = have_traj_ ? traj_in_.bad_streak : 0;
  if (have_traj_) {
    const std::int64_t age = now - traj_in_.published_ns;
    const auto silent = static_cast<std::int32_t>(age / nmpc.health.period_ns) - 1;
    if (silent > bad) bad = silent;
  }

  // 3. Failsafe machine.
  runtime::FailsafeInputs in;
  in.t_s = t_s;
  in.command = static_cast<Command>(cmd_.exchange(0, std::memory_order_acq_rel));
  in.shutdown = runtime::shutdown_requested();
  in.state_received = have_meas_;
  // Age of the sample the controllers fly on (an outlier withheld by the gate ages it);
  // validity of the newest raw one (a NaN sample is reported at once).
  in.state_age_s = have_gated_ ? static_cast<double>(now - gated_meas_.stamp_ns) * 1e-9 : 1e9;
  in.state_valid = have_meas_ && last_meas_.valid && flight::state_is_finite(last_meas_.x);
  in.nmpc_bad_streak = bad;
  in.actuator_error_streak = guarded_.error_streak();
  in.output_invalid = guarded_.last_invalid();
  const ControlSource src = fsm_.step(in);

  // 4. Output.
  flight::AllocationTickResult r;
  switch (src) {
    case ControlSource::kNmpc:
      if (takeoff_s.load(std::memory_order_relaxed) < 0.0) {  // first tracking tick: take off
        // The simulated world starts on its sample grid (at or just before now), so samples
        // fall where the thread phases expect them; the reference starts at the same instant.
        const std::int64_t to_ns = s_.sim ? s_.sim->release_rt(now) : now;
        const double to_s = static_cast<double>(to_ns) * 1e-9;
        s_.reference->set_takeoff_rt(to_s);
        takeoff_s.store(to_s, std::memory_order_relaxed);
        // The observer starts here, from the state the vehicle takes off in (as omav_sim's
        // starts at t = 0), and predicts with this tick's wrench below.
        if (s_.observer && have_gated_ && !observer_ready_) {
          s_.observer->reset(gated_meas_.x);
          ekf_t_ns_ = to_ns;
          observer_ready_ = true;
        }
      }
      r = alloc_task_.step(now, traj_in_.traj, true);
      nmpc_ticks.fetch_add(1, std::memory_order_relaxed);
      last_tracking_t_s.store(t_s, std::memory_order_relaxed);
      break;
    case ControlSource::kPd: {
      ControllerInput ci;
      ci.t_s = t_s;
      ci.x = have_gated_ ? gated_meas_.x : last_meas_.x;
      ci.x.q_WB.normalize();
      ci.w_applied = last_result_.w_cmd;
      ci.d_hat = d_hat;
      ci.ref = s_.reference;
      WrenchTrajectory pd_traj;
      s_.pd->compute(ci, pd_traj);
      r = alloc_task_.step_wrench(now, pd_traj.w0, Vec6::Zero(), true);
      pd_ticks.fetch_add(1, std::memory_order_relaxed);
      break;
    }
    case ControlSource::kHoverHold:
      r = alloc_task_.step_wrench(now, hover_wrench(s_.model, last_good_q_), Vec6::Zero(), true);
      hold_ticks.fetch_add(1, std::memory_order_relaxed);
      break;
    case ControlSource::kIdle:
      r = alloc_task_.step_wrench(now, Wrench{}, Vec6::Zero(), true);
      break;
    case ControlSource::kZero:
      r = alloc_task_.step(now, traj_in_.traj, false);
      zero_ticks.fetch_add(1, std::memory_order_relaxed);
      break;
  }
  if (!runtime::command_is_finite(guarded_.last_sent()))
    nan_commands_to_hal.fetch_add(1, std::memory_order_relaxed);
  blocked_commands.store(guarded_.blocked(), std::memory_order_relaxed);
  output_errors.store(guarded_.errors(), std::memory_order_relaxed);
  last_result_ = r;

  // 5. The wrench the allocation achieves from now on (as omav_sim feeds it): the EKF predicts
  // with it up to the next sample (step 1).
  if (r.alloc.wrench_achieved.stacked().allFinite()) ekf_wrench_ = r.alloc.wrench_achieved;

  mode.store(static_cast<std::uint8_t>(fsm_.mode()), std::memory_order_relaxed);
  source.store(static_cast<std::uint8_t>(src), std::memory_order_relaxed);
  reason.store(static_cast<std::uint8_t>(fsm_.reason()), std::memory_order_relaxed);
  transitions.store(fsm_.transitions(), std::memory_order_relaxed);
  recoveries.store(fsm_.recoveries(), std::memory_order_relaxed);

  // 6. Log (fixed capacity, push() never allocates) while flying.
  const double t_takeoff = takeoff_s.load(std::memory_order_relaxed);
  if (log_ && t_takeoff >= 0.0 && fsm_.mode() != FlightMode::kDisarmed) {
    if (s_.sim) s_.sim->read_truth_rt(truth_);
    telemetry::LogSample ls;
    ls.t_s = t_s - t_takeoff;  // flight time, as omav_sim logs it
    const ReferencePoint rp = s_.reference->evaluate(t_s);
    ls.p_ref_W_m = rp.p_W_m;
    ls.euler_ref_rad = euler_zyx(rp.q_WB);
    ls.v_ref_W_m_s = rp.v_W_m_s;
    ls.w_ref_B_rad_s = rp.w_B_rad_s;
    const RigidBodyState& x = s_.sim ? truth_.x : last_meas_.x;  // logged: truth, else the raw sample
    ls.p_W_m = x.p_W_m;
    ls.euler_rad = euler_zyx(x.q_WB);
    ls.v_W_m_s = x.v_W_m_s();
    ls.w_B_rad_s = x.w_B_rad_s;
    ls.wrench_cmd = r.w_cmd.stacked();
    ls.wrench_rate_cmd = src == ControlSource::kNmpc ? traj_in_.traj.wdot : Vec6::Zero();
    ls.disturbance_hat = stacked(d_hat);
    if (s_.sim) ls.disturbance_true = stacked(truth_.d);
    ls.rotor_speed_rad_s = r.cmd.rotor_speed_rad_s;
    ls.tilt_cmd_rad = r.cmd.tilt_rad;
    ls.tilt_rate_eq8_rad_s = r.alloc.tilt_rate_rad_s;
    if (s_.sim) {
      ls.tilt_rad = truth_.tilt_rad;
      ls.tilt_rate_rad_s = truth_.tilt_rate_rad_s;
    }
    ls.tilt_cmd_rate_rad_s = r.tilt_step_rate_rad_s;
    ls.saturated = r.alloc.saturated;
    ls.controller_status = static_cast<std::uint8_t>(traj_in_.status);
    log_->push(ls);
  }
}

}  // namespace omav::fc
