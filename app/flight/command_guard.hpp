#pragma once
// Last line of defence before the HAL: a command with any non-finite or out-of-range entry
// is never written. guard_command() replaces it by the last good command (or by zero
// rotors when there is none) and reports it, so NaN never reaches the motors.
#include <cmath>

#include "hal/actuator_output.hpp"

namespace omav::flight {

/// True if every used entry of cmd is finite and the counts are within capacity.
/// Real-time safe: noexcept, no heap.
inline bool command_is_finite(const hal::ActuatorCommand& cmd) noexcept {
  if (cmd.n_units < 0 || cmd.n_units > kMaxTiltUnits || cmd.n_rotors < 0 ||
      cmd.n_rotors > kMaxRotors)
    return false;
  for (int i = 0; i < cmd.n_units; ++i)
    if (!std::isfinite(cmd.tilt_rad[static_cast<std::size_t>(i)])) return false;
  for (int i = 0; i < cmd.n_rotors; ++i) {
    const double w = cmd.rotor_speed_rad_s[static_cast<std::size_t>(i)];
    if (!std::isfinite(w) || w < 0.0) return false;
  }
  return true;
}

/// A disarmed command: all rotors at zero, tilts held at `hold` (or zero).
inline hal::ActuatorCommand zero_command(std::int64_t stamp_ns, int n_units, int n_rotors,
                                         const hal::ActuatorCommand* hold = nullptr) noexcept {
  hal::ActuatorCommand c;
  c.stamp_ns = stamp_ns;
  c.armed = false;
  c.n_units = n_units;
  c.n_rotors = n_rotors;
  if (hold && command_is_finite(*hold)) c.tilt_rad = hold->tilt_rad;
  return c;
}

/// Guards cmd in place against `last_good`: returns false (and overwrites cmd with the last
/// good command, or zero rotors) if cmd was not finite; otherwise stores it as last good.
/// Real-time safe: noexcept, no heap.
inline bool guard_command(hal::ActuatorCommand& cmd, hal::ActuatorCommand& last_good) noexcept {
  if (command_is_finite(cmd)) {
    last_good = cmd;
    return true;
  }
  const std::int64_t stamp = cmd.stamp_ns;
  if (command_is_finite(last_good)) {
    cmd = last_good;
  } else {
    cmd = zero_command(stamp, 0, 0);
  }
  cmd.stamp_ns = stamp;
  return false;
}

}  // namespace omav::flight
