#include "app/flight/failsafe.hpp"

namespace omav::flight {

const char* to_string(FlightMode m) noexcept {
  switch (m) {
    case FlightMode::kDisarmed: return "disarmed";
    case FlightMode::kArmed: return "armed";
    case FlightMode::kTracking: return "tracking";
    case FlightMode::kFailsafe: return "failsafe";
  }
  return "unknown";
}
const char* to_string(FailsafeReason r) noexcept {
  switch (r) {
    case FailsafeReason::kNone: return "none";
    case FailsafeReason::kStateStale: return "state_stale";
    case FailsafeReason::kStateInvalid: return "state_invalid";
    case FailsafeReason::kNmpcUnhealthy: return "nmpc_unhealthy";
    case FailsafeReason::kActuatorError: return "actuator_error";
    case FailsafeReason::kOutputInvalid: return "output_invalid";
  }
  return "unknown";
}
const char* to_string(ControlSource s) noexcept {
  switch (s) {
    case ControlSource::kZero: return "zero";
    case ControlSource::kIdle: return "idle";
    case ControlSource::kNmpc: return "nmpc";
    case ControlSource::kPd: return "pd";
    case ControlSource::kHoverHold: return "hover_hold";
  }
  return "unknown";
}

void FailsafeMachine::enter(FlightMode m, FailsafeReason r) noexcept {
  if (m != mode_) ++transitions_;
  mode_ = m;
  if (m == FlightMode::kArmed) reason_ = FailsafeReason::kNone;  // a new flight
  if (r != FailsafeReason::kNone) reason_ = r;                   // latched until re-armed
  unusable_since_s_ = -1.0;
  healthy_streak_ = 0;
}

ControlSource FailsafeMachine::step(const FailsafeInputs& in) noexcept {
  // Orderly disarm has priority over everything, from every mode.
  if (in.shutdown) shut_down_ = true;
  if (shut_down_ || in.command == Command::kDisarm) {
    if (mode_ != FlightMode::kDisarmed) enter(FlightMode::kDisarmed, FailsafeReason::kNone);
    if (in.command == Command::kArm || in.command == Command::kTrack) ++rejected_;
    return ControlSource::kZero;
  }
  const bool usable = state_usable(in);

  switch (mode_) {
    case FlightMode::kDisarmed:
      if (in.command == Command::kArm) {
        if (usable && in.state_valid) {
          enter(FlightMode::kArmed, FailsafeReason::kNone);
          return ControlSource::kIdle;
        }
        ++rejected_;
      } else if (in.command == Command::kTrack) {
        ++rejected_;
      }
      return ControlSource::kZero;

    case FlightMode::kArmed:
      if (!usable || !in.state_valid) {  // on the ground without a good state: do not stay armed
        enter(FlightMode::kDisarmed, FailsafeReason::kNone);
        return ControlSource::kZero;
      }
      if (in.command == Command::kTrack) {
        enter(FlightMode::kTracking, FailsafeReason::kNone);
        return ControlSource::kNmpc;
      }
      if (in.command == Command::kArm) ++rejected_;
      return ControlSource::kIdle;

    case FlightMode::kTracking: {
      FailsafeReason r = FailsafeReason::kNone;
      if (!usable) r = (!in.state_received || !in.state_valid) ? FailsafeReason::kStateInvalid
                                                               : FailsafeReason::kStateStale;
      else if (in.output_invalid) r = FailsafeReason::kOutputInvalid;
      else if (in.nmpc_bad_streak > p_.nmpc_bad_cycles) r = FailsafeReason::kNmpcUnhealthy;
      else if (in.actuator_error_streak >= p_.actuator_error_cycles) r = FailsafeReason::kActuatorError;
      if (in.command == Command::kArm || in.command == Command::kTrack) ++rejected_;
      if (r == FailsafeReason::kNone) return ControlSource::kNmpc;
      enter(FlightMode::kFailsafe, r);
      break;  // fall through to the failsafe output below
    }
    case FlightMode::kFailsafe:
      if (in.command == Command::kArm || in.command == Command::kTrack) ++rejected_;
      break;
  }

  // Failsafe.
  if (in.actuator_error_streak >= p_.actuator_disarm_cycles) {
    enter(FlightMode::kDisarmed, FailsafeReason::kNone);
    return ControlSource::kZero;
  }
  if (usable) {
    unusable_since_s_ = -1.0;
    const bool recoverable = reason_ == FailsafeReason::kStateStale ||
                             reason_ == FailsafeReason::kStateInvalid ||
                             reason_ == FailsafeReason::kNmpcUnhealthy;
    const bool healthy = in.state_valid && in.nmpc_bad_streak <= p_.nmpc_bad_cycles &&
                         in.actuator_error_streak == 0 && !in.output_invalid;
    healthy_streak_ = healthy ? healthy_streak_ + 1 : 0;
    if (recoverable && p_.recovery_cycles > 0 && healthy_streak_ >= p_.recovery_cycles) {
      ++recoveries_;
      ++transitions_;
      mode_ = FlightMode::kTracking;  // reason_ stays as the last failsafe cause
      healthy_streak_ = 0;
      return ControlSource::kNmpc;
    }
    return ControlSource::kPd;
  }
  healthy_streak_ = 0;
  if (unusable_since_s_ < 0.0) unusable_since_s_ = in.t_s;
  if (in.t_s - unusable_since_s_ >= p_.hold_timeout_s) {
    enter(FlightMode::kDisarmed, FailsafeReason::kNone);
    return ControlSource::kZero;
  }
  return ControlSource::kHoverHold;
}

}  // namespace omav::flight
