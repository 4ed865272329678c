#include "app/flight/allocation_task.hpp"

#include <algorithm>
#include <cmath>

namespace omav::flight {

AllocationTask::AllocationTask(Allocator& allocator, hal::ActuatorOutput& output, double period_s) noexcept
    : alloc_(allocator), out_(output), period_s_(period_s) {
  const PlatformGeometry& g = alloc_.geometry();
  last_cmd_.n_units = g.n_units;
  last_cmd_.n_rotors = g.n_rotors();
  for (int i = 0; i < g.n_units; ++i) {
    const auto& u = g.units[static_cast<std::size_t>(i)];
    last_cmd_.tilt_rad[static_cast<std::size_t>(i)] = u.tilt_locked ? u.locked_angle_rad : 0.0;
  }
}

AllocationTickResult AllocationTask::step(std::int64_t now_ns, double t_s, const WrenchTrajectory& traj,
                                          bool armed) noexcept {
  if (!traj.valid) {
    // Nothing to apply yet: repeat the previous command (disarmed until the first one).
    AllocationTickResult r;
    ++n_.ticks;
    r.cmd = last_cmd_;
    r.cmd.stamp_ns = now_ns;
    r.cmd.armed = armed && has_last_;
    if (!r.cmd.armed) r.cmd.rotor_speed_rad_s.fill(0.0);
    r.output = out_.write(r.cmd);
    if (r.output != hal::OutputStatus::kOk) ++n_.output_errors;
    r.alloc = last_alloc_;
    return r;
  }
  return step_wrench(now_ns, traj.at(t_s), traj.rate_at(t_s), armed);
}

AllocationTickResult AllocationTask::step_wrench(std::int64_t now_ns, const Wrench& w, const Vec6& wdot,
                                                 bool armed) noexcept {
  AllocationTickResult r;
  ++n_.ticks;
  r.w_cmd = w;
  r.wdot_applied = wdot;
  AllocationResult a = last_alloc_;
  if (!alloc_.allocate(w, wdot, a)) {
    r.rejected = true;
    ++n_.rejected;
    a = last_alloc_;  // repeat the previous command
  }
  if (a.saturated) ++n_.saturated;
  r.alloc = a;

  emit(now_ns, a.tilt_rad, a.rotor_speed_rad_s, armed, r);
  last_alloc_ = a;
  return r;
}

AllocationTickResult AllocationTask::step_idle(std::int64_t now_ns) noexcept {
  AllocationTickResult r;
  ++n_.ticks;
  const PlatformGeometry& g = alloc_.geometry();
  std::array<double, kMaxTiltUnits> rest{};
  for (int i = 0; i < g.n_units; ++i) {
    const auto& u = g.units[static_cast<std::size_t>(i)];
    rest[static_cast<std::size_t>(i)] = u.tilt_locked ? u.locked_angle_rad : 0.0;
  }
  r.alloc = last_alloc_;
  emit(now_ns, rest, std::array<double, kMaxRotors>{}, true, r);
  return r;
}

void AllocationTask::emit(std::int64_t now_ns, const std::array<double, kMaxTiltUnits>& tilt_rad,
                          const std::array<double, kMaxRotors>& rotor_speed_rad_s, bool armed,
                          AllocationTickResult& r) noexcept {
  hal::ActuatorCommand& c = r.cmd;
  c = last_cmd_;
  c.stamp_ns = now_ns;
  c.armed = armed;
  const PlatformGeometry& g = alloc_.geometry();
  c.n_units = g.n_units;
  c.n_rotors = g.n_rotors();
  double max_rate = 0.0;
  for (int i = 0; i < g.n_units; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    if (has_last_) max_rate = std::max(max_rate, std::abs(tilt_rad[ii] - last_cmd_.tilt_rad[ii]) / period_s_);
    c.tilt_rad[ii] = tilt_rad[ii];
  }
  for (int k = 0; k < c.n_rotors; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    c.rotor_speed_rad_s[kk] = armed ? rotor_speed_rad_s[kk] : 0.0;
  }
  r.tilt_step_rate_rad_s = max_rate;
  r.output = out_.write(c);
  if (r.output != hal::OutputStatus::kOk) ++n_.output_errors;
  last_cmd_ = c;
  has_last_ = true;
}

}  // namespace omav::flight
