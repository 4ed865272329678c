#include "app/omav_fc/sim_bridge.hpp"

#include "app/runtime/periodic_loop.hpp"

namespace omav::fc {

SimWorld::SimWorld(sim::Plant& plant, double state_rate_hz, const faults::FaultPlan& faults) noexcept
    : plant_(plant),
      faults_(faults),
      state_period_ns_(static_cast<std::int64_t>(1e9 / state_rate_hz + 0.5)),
      state_in_(meas_),
      act_out_(cmd_) {}

bool SimWorld::StateIn::read_latest(hal::StateMeasurement& out) noexcept {
  if (b_.update()) has_ = true;
  if (!has_) return false;
  out = b_.front();
  return true;
}

hal::OutputStatus SimWorld::ActOut::write(const hal::ActuatorCommand& cmd) noexcept {
  b_.write(cmd);
  return hal::OutputStatus::kOk;
}

void SimWorld::advance_to_rt(std::int64_t t_ns) noexcept {
  if (!released_) {
    const std::int64_t to = takeoff_ns_.load(std::memory_order_acquire);
    if (to >= 0 && t_ns >= to) {
      // Plant time 0 = take-off, already on the sample grid (release_at): the samples fall on
      // the sim thread's ticks at phase 0 (and the allocation, phased after it, reads them fresh).
      released_ = true;
      offset_ns_ = to;
    } else if (t_ns >= next_paused_ns_) {  // frozen world: fresh samples of the initial state
      next_paused_ns_ = t_ns + state_period_ns_;
      hal::StateMeasurement m = plant_.measure_exact();  // as omav_sim's pre-flight sample
      m.stamp_ns = t_ns;
      meas_.write(m);
      samples_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (released_ && !freeze_done_ && faults_.cpu_freeze_at_s >= 0.0 &&
      static_cast<double>(t_ns - offset_ns_) * 1e-9 >= faults_.cpu_freeze_at_s) {
    // Fault: hold this CPU (sim and allocation threads) without stepping the world; the world
    // then catches up to wall-clock time at once, as after a hypervisor freeze.
    freeze_done_ = true;
    const std::int64_t until = runtime::monotonic_ns() + static_cast<std::int64_t>(faults_.cpu_freeze_ms * 1e6);
    while (runtime::monotonic_ns() < until) {
    }
  }
  // The world up to wall-clock time t_ns, in omav_sim's order: at each physics instant the
  // sample due then (plant time 0, one state period, ...), then the step with the newest
  // command. With the same seed the noise and gust sequences are omav_sim's.
  hal::ActuatorCommand cmd;
  while (released_) {
    if (plant_.time_ns() >= next_sample_ns_) {
      next_sample_ns_ += state_period_ns_;
      hal::StateMeasurement m = plant_.measure();
      m.stamp_ns += offset_ns_;  // plant time → runtime time
      meas_.write(m);
      samples_.fetch_add(1, std::memory_order_relaxed);
    }
    if (plant_.time_ns() + offset_ns_ >= t_ns) break;
    if (cmd_.read(cmd)) plant_.set_command(cmd);
    plant_.step();
    steps_.fetch_add(1, std::memory_order_relaxed);
  }
  flight::PlantTruth& tr = truth_.back();
  tr.t_s = plant_.time_s();
  tr.x = plant_.state();
  tr.tilt_rad = plant_.tilt_rad();
  tr.tilt_rate_rad_s = plant_.tilt_rate_rad_s();
  tr.d = plant_.disturbance();
  truth_.publish();
}

}  // namespace omav::fc
