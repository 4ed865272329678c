#pragma once
// The flight-mode state machine, run by the flight step's allocation half once per tick
// (plain code, no OS, no time source of its own: everything arrives in FailsafeInputs).
//
//   disarmed --arm (fresh valid state)--> armed --track--> tracking
//   tracking --no usable state | NMPC bad > K cycles | actuator errors--> failsafe
//   any --disarm | SIGINT/SIGTERM--> disarmed (zero rotor commands)
//   armed --no usable state--> disarmed
//   failsafe --no usable state for hold_timeout_s | actuator errors persisting--> disarmed
//   failsafe (state or NMPC reason) --recovery_cycles healthy ticks--> tracking
//
// "Usable state": the sample the controllers fly on (the newest one the observer accepted)
// is fresh by the one age rule (app/flight/state_age.hpp): neither stale nor stamped in the
// future. A withheld bad sample alone is not a failsafe (the controllers keep the last good
// one); once that one is no longer fresh the reason is state_invalid if the newest sample
// is invalid/non-finite, else state_stale.
// In failsafe the PD controller takes over inside the allocation thread whenever the state
// is usable; without a usable state the last hover wrench is held until the timeout.
// A failsafe entered for a stale/invalid state or an unhealthy NMPC ends after
// recovery_cycles consecutive ticks with a usable state and a healthy NMPC (transient
// dropouts, e.g. a frozen core); actuator and output faults are latched until disarm.
// step() is noexcept, allocation-free.
#include <cstdint>

#include "app/flight/failsafe_params.hpp"
#include "app/flight/state_age.hpp"

namespace omav::flight {

enum class FlightMode : std::uint8_t { kDisarmed = 0, kArmed, kTracking, kFailsafe };
enum class FailsafeReason : std::uint8_t {
  kNone = 0,
  kStateStale,      // newest state older than stale_state_periods NMPC periods
  kStateInvalid,    // state flagged invalid or non-finite
  kNmpcUnhealthy,   // NMPC overran / failed for more than nmpc_bad_cycles cycles
  kActuatorError,   // HAL write errors for actuator_error_cycles consecutive ticks
  kOutputInvalid,   // the allocation produced a non-finite command (never sent)
};
enum class Command : std::uint8_t { kNone = 0, kArm, kTrack, kDisarm };

/// What the allocation thread must output this tick.
enum class ControlSource : std::uint8_t {
  kZero = 0,   // disarmed: every rotor at zero (ActuatorCommand::armed = false)
  kIdle,       // armed on the ground: rotors at idle, no controller
  kNmpc,       // apply the NMPC's wrench trajectory
  kPd,         // PD controller inside the allocation thread
  kHoverHold,  // no usable state: hold the last hover wrench
};

const char* to_string(FlightMode m) noexcept;
const char* to_string(FailsafeReason r) noexcept;
const char* to_string(ControlSource s) noexcept;

struct FailsafeInputs {
  double t_s{0.0};                 // allocation tick time
  Command command{Command::kNone};  // operator command consumed this tick
  bool shutdown{false};            // SIGINT/SIGTERM received
  bool state_received{false};      // a state sample has been received
  SampleAge state_age{SampleAge::kStale};  // age of the sample the controllers fly on
  bool state_valid{false};         // the newest sample: valid flag and all components finite
  int nmpc_bad_streak{0};          // consecutive NMPC cycles overrun or failed
  int actuator_error_streak{0};    // consecutive ticks whose HAL write failed
  bool output_invalid{false};      // last tick's command was non-finite (and was blocked)
};

class FailsafeMachine {
 public:
  explicit FailsafeMachine(const FailsafeParams& p) noexcept : p_(p) {}

  /// Advance one tick and return what to output. Real-time safe: noexcept, no heap.
  ControlSource step(const FailsafeInputs& in) noexcept;

  FlightMode mode() const noexcept { return mode_; }
  /// Why failsafe was last entered (kept after the disarm, cleared by the next arm).
  FailsafeReason reason() const noexcept { return reason_; }
  std::uint32_t transitions() const noexcept { return transitions_; }
  std::uint32_t rejected_commands() const noexcept { return rejected_; }
  std::uint32_t recoveries() const noexcept { return recoveries_; }

 private:
  bool state_usable(const FailsafeInputs& in) const noexcept {
    return in.state_received && in.state_age == SampleAge::kFresh;
  }
  void enter(FlightMode m, FailsafeReason r) noexcept;

  FailsafeParams p_;
  FlightMode mode_{FlightMode::kDisarmed};
  FailsafeReason reason_{FailsafeReason::kNone};
  double unusable_since_s_{-1.0};
  int healthy_streak_{0};
  std::uint32_t recoveries_{0};
  bool shut_down_{false};
  std::uint32_t transitions_{0};
  std::uint32_t rejected_{0};
};

}  // namespace omav::flight
