#include "app/omav_fc/flight_runtime.hpp"

#include <chrono>

#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/signals.hpp"

namespace omav::fc {

namespace {
std::int64_t period_ns(double hz) { return static_cast<std::int64_t>(1e9 / hz + 0.5); }
constexpr std::uint64_t kOpsViewTicks = 4;  // OpsView's reference position every 4th tick (50 Hz)

const runtime::RtClock& clock_of(const FlightSetup& s) {
  return s.clock != nullptr ? *s.clock : runtime::monotonic_clock();
}

// The step measures compute times and control deadlines on the runtime's clock.
flight::FlightParts parts_of(const FlightSetup& s) {
  flight::FlightParts p = s.parts;
  p.stopwatch = &clock_of(s);
  return p;
}
}  // namespace

FlightRuntime::FlightRuntime(const FlightSetup& s)
    : s_(s), clock_(clock_of(s)), log_(s.log), step_(s.step, parts_of(s)) {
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

double FlightRuntime::now_s() const noexcept { return hal::ns_to_s(time_.runtime_from_monotonic(clock_.now_ns())); }

const OpsView& FlightRuntime::ops_view() noexcept {
  ops_view_.read(ops_view_copy_);
  return ops_view_copy_;
}

const flight::FlightStatus& FlightRuntime::status() noexcept {
  alloc_status_.read(status_.alloc);
  control_status_.read(status_.control);
  return status_;
}

void FlightRuntime::thread_main(ThreadInfo& ti, const runtime::ThreadRtParams& p, int which) {
  ti.rt_report = runtime::setup_this_thread(ti.health.name, p);
  runtime::rt_monitor::attach_this_thread(&ti.slot);
  ready_.fetch_add(1, std::memory_order_acq_rel);
  std::int64_t start = 0;
  while ((start = start_ns_.load(std::memory_order_acquire)) == 0) clock_.sleep_until_ns(clock_.now_ns() + 1000000);
  start += p.phase_ns;
  runtime::PeriodicLoop loop(ti.health, clock_);
  switch (which) {
    case 0: loop.run(stop_, [this](const runtime::Tick& t) noexcept { sim_tick(t); }, start); break;
    case 1:
      // Two stages: observe the sample (phase_us), output with the newest plan (output_phase_us).
      loop.run(stop_, [this](const runtime::Tick& t) noexcept { alloc_observe_tick(t); }, start,
               s_.rt.allocation_output_offset_ns(),
               [this](const runtime::Tick& t) noexcept { alloc_output_tick(t); });
      break;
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
  // Common start on a 10 ms boundary 20 ms from now; the runtime time base starts there
  // (written before the release below, read by the threads after it).
  const std::int64_t now = clock_.now_ns();
  const std::int64_t start = (now / 10000000 + 3) * 10000000;
  time_.t0_mono_ns = start;
  start_ns_.store(start, std::memory_order_release);
  std::this_thread::sleep_for(std::chrono::duration<double>(warmup_s + 0.03));
}

bool FlightRuntime::arm(double timeout_s) {
  using flight::Command;
  using flight::FlightMode;
  runtime::rt_monitor::arm();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  command(Command::kArm);
  while (status().alloc.mode != FlightMode::kArmed) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (cmd_.load() == 0 && status().alloc.mode == FlightMode::kDisarmed)
      command(Command::kArm);  // rejected (no state yet): ask again
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  command(Command::kTrack);
  while (status().alloc.mode != FlightMode::kTracking) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void FlightRuntime::stop(double hold_zero_s) {
  if (n_threads_ == 0) return;
  command(flight::Command::kDisarm);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (status().alloc.mode != flight::FlightMode::kDisarmed && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::duration<double>(hold_zero_s));  // zeros go out
  runtime::rt_monitor::disarm();
  stop_.store(true, std::memory_order_release);
  for (int i = 0; i < n_threads_; ++i)
    if (threads_[i].joinable()) threads_[i].join();
  n_threads_ = 0;
  status();
}

// ---- sim thread (1 kHz): the world, stepped against the clock ----------------------------
void FlightRuntime::sim_tick(const runtime::Tick& t) noexcept {
  s_.sim->advance_to_rt(time_.runtime_from_monotonic(t.release_ns));
}

// ---- NMPC thread (100 Hz): the flight step's control half ---------------------------------
// `now` is the instant the tick reads its input (not its scheduled release: a late wake-up
// must not make a fresh sample look stamped in the future). The plan is handed over right
// after the feedback; the preparation for the next tick runs after that, off the
// sample-to-actuation path.
void FlightRuntime::nmpc_tick(const runtime::Tick& t) noexcept {
  est_.update();
  flight::ControlTiming timing;
  timing.missed = t.index > 0 && t.index - nmpc_last_index_ > 1;
  timing.deadline_ns = t.release_ns + nmpc.health.period_ns;
  nmpc_last_index_ = t.index;
  const flight::ControlOutput out = step_.control(time_.runtime_from_monotonic(clock_.now_ns()), est_.front(), timing);
  traj_.write(out.msg);
  if (s_.horizon_source != nullptr && est_.front().flying) publish_horizon(est_.front().takeoff_ns);
  step_.prepare_control();
  control_status_.write(out.status);
}

// The solver's nodes x_k at flight time t0 + k Δt (paper eq. 9: p_W, v_B, q, ω_B of x), after
// this tick's feedback. Fixed-size copy into the buffer's back slot: no heap, no lock.
void FlightRuntime::publish_horizon(std::int64_t takeoff_ns) noexcept {
  const nmpc::NmpcSolverBase& sol = s_.horizon_source->solver();
  HorizonView& h = horizon_.back();
  const int n = sol.horizon() + 1 < HorizonView::kMaxNodes ? sol.horizon() + 1 : HorizonView::kMaxNodes;
  for (int k = 0; k < n; ++k) {
    const nmpc::VecX& xk = sol.x(k);
    RigidBodyState& x = h.x[static_cast<std::size_t>(k)];
    x.p_W_m = xk.segment<3>(nmpc::kP);
    x.v_B_m_s = xk.segment<3>(nmpc::kV);
    x.q_WB = Quat(xk(nmpc::kQ), xk(nmpc::kQ + 1), xk(nmpc::kQ + 2), xk(nmpc::kQ + 3)).normalized();
    x.w_B_rad_s = xk.segment<3>(nmpc::kW);
    h.stamp_ns[static_cast<std::size_t>(k)] =
        hal::saturating_add(takeoff_ns, static_cast<std::int64_t>((sol.t0() + k * sol.dt()) * 1e9));
  }
  h.n = n;
  horizon_.publish();
}

// ---- allocation/output thread (200 Hz): the flight step's allocation half ----------------
// Stage 1 (phase_us, just after the state sample): observe it (gating, EKF) and hand the
// estimate to the NMPC. Stage 2 (output_phase_us, after the NMPC's feedback): the allocation
// tick with the newest plan and the HAL write. Without output_phase_us both run at once.
bool FlightRuntime::read_sample(hal::StateMeasurement& m) noexcept {
  const bool have = s_.state_input->read_latest(m);
  if (have && s_.sample_faults) s_.sample_faults->apply(flying_, hal::flight_time_s(now_rt(), takeoff_ns_), m);
  return have;
}

void FlightRuntime::alloc_observe_tick(const runtime::Tick& t) noexcept {
  if (s_.rt.allocation_output_offset_ns() < 0) {
    alloc_output_tick(t);
    return;
  }
  hal::StateMeasurement m;
  if (read_sample(m)) {
    step_.observe(now_rt(), m);  // the clock read after the sample: never before its stamp
    est_.write(step_.estimate());
  }
}

void FlightRuntime::alloc_output_tick(const runtime::Tick& t) noexcept {
  hal::StateMeasurement m;
  const bool have = read_sample(m);  // a sample newer than stage 1's (repeats are ignored)
  // The tick's time is its scheduled release (the log's grid, the plan evaluated on it);
  // the age rule uses the clock read after the HAL read (a late wake-up is not "the future").
  const std::int64_t now = time_.runtime_from_monotonic(t.release_ns);

  flight::AllocationInput in;
  in.sample = have ? &m : nullptr;
  in.read_ns = now_rt();
  in.trajectory = traj_.read(traj_in_) ? &traj_in_ : nullptr;
  if (in.trajectory != nullptr && traj_in_.x0_stamp_ns >= 0)  // a new plan: how old was its x0
    sample_to_x0.record(hal::saturating_sub(traj_in_.published_ns, traj_in_.x0_stamp_ns));
  in.command = static_cast<flight::Command>(cmd_.exchange(0, std::memory_order_acq_rel));
  in.shutdown = runtime::shutdown_requested();
  if (s_.link != nullptr && s_.link->take(op_)) in.op = &op_;  // at most one per period
  flight::AllocationOutput out = step_.allocate(now, in);
  if (out.plan_x0_stamp_ns >= 0)  // the HAL write above used a plan from this sample
    sample_to_actuation.record(hal::saturating_sub(now_rt(), out.plan_x0_stamp_ns));
  // Before the reply: a `track` the operator thread sends next sees this tick's slots.
  slots_in_use_.store(out.status.slots_in_use, std::memory_order_release);
  if (out.replied && s_.link != nullptr) {
    // After the HAL write: a kill's latency ends here if every rotor command is zero.
    const hal::ActuatorCommand& sent = step_.last_sent();
    bool zero = !sent.armed;
    for (int k = 0; k < sent.n_rotors; ++k) zero = zero && sent.rotor_speed_rad_s[static_cast<std::size_t>(k)] == 0.0;
    s_.link->answer(out.reply, t.release_ns, clock_.now_ns(), zero);
  }

  if (out.took_off) {
    takeoff_ns_ = out.status.takeoff_ns;
    takeoff_pub_.store(takeoff_ns_, std::memory_order_release);  // lock-free (std::atomic<int64_t>)
    if (s_.sim) s_.sim->release_at(takeoff_ns_);
    if (s_.faulty_output) s_.faulty_output->set_takeoff(takeoff_ns_);
  }
  flying_ = out.status.flying;
  const flight::StateEstimate est = step_.estimate();
  est_.write(est);
  {
    // Before the status: the telemetry thread reads the status first, then this, so the view
    // it combines with a status is never older than that status (the slot of a new track).
    OpsView& v = ops_view_.back();
    v.now_ns = now;
    v.has_state = est.has_state;
    v.stamp_ns = est.m.stamp_ns;
    v.p_W_m = est.m.x.p_W_m;
    v.q_WB = est.m.x.q_WB;
    if (alloc_ticks_++ % kOpsViewTicks == 0) {  // the reference pose at 50 Hz (an evaluation)
      const ReferencePoint rp = est.ref.evaluate(est.flying ? hal::flight_time_s(now, est.takeoff_ns) : 0.0);
      ref_view_W_m_ = rp.p_W_m;
      ref_view_q_WB_ = rp.q_WB;
    }
    v.p_ref_W_m = ref_view_W_m_;
    v.ref_slot = est.ref.slot();
    ops_view_.publish();
  }
  {
    OutputView& o = output_view_.back();
    o.now_ns = now;
    o.has_state = est.has_state;
    o.q_WB = est.m.x.q_WB;
    o.p_ref_W_m = ref_view_W_m_;
    o.q_ref_WB = ref_view_q_WB_;
    if (out.log_valid) wrench_view_ = out.log.wrench_cmd;
    o.wrench_cmd = wrench_view_;
    o.d_hat = est.d_hat;
    o.sent = step_.last_sent();
    output_view_.publish();
  }
  alloc_status_.write(out.status);

  if (log_ && out.log_valid) {  // lock-free ring: push() never allocates or waits (full: counted)
    if (s_.sim) {
      s_.sim->read_truth_rt(truth_);  // the newest truth (kept if none arrived since)
      flight::apply_truth(out.log, truth_);
    }
    log_->push(out.log);
  }
}

}  // namespace omav::fc
