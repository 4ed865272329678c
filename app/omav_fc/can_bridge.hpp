#pragma once
// --hal can for omav_fc (issue 6): actuator output = drivers/can_hal::CanHal (DroneCAN over
// a SocketCAN interface, telemetry health folded into write() when
// can.telemetry.health_fault_fails_write, so silent/erroring ESCs and servos reach the
// runtime's failsafe as actuator write errors), state input = drivers/udp_state::UdpStateInput
// (samples from app/can_plant_emulator, or any sender of state_packet.hpp).
//
// Time bases (hal/time_base.hpp): the CanHal clock is absolute CLOCK_MONOTONIC (as CanHal
// requires); the state packets are stamped with the sender's CLOCK_MONOTONIC and moved into
// runtime time by the runtime's TimeBase (saturating: a forged stamp cannot wrap).
//
//   fc::CanBridge can;
//   if (!can.open(cfg, iface, port, &err, &warn)) ... (start-up: allocates, syscalls, thread)
//   setup.state_input = &can.state_input(); (actuator_output() behind the fault wrapper)
//   fc::FlightRuntime rt(setup);  can.bind(rt.time_base());  rt.start(...)
//
// Real-time paths (state_input().read_latest, actuator_output().write) are noexcept, never
// block and never allocate; summary() is for the non-RT telemetry thread.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "app/config/can_config.hpp"
#include "app/runtime/rt_clock.hpp"
#include "drivers/can_hal/can_hal.hpp"
#include "drivers/udp_state/udp_state.hpp"
#include "hal/state_input.hpp"
#include "hal/time_base.hpp"

namespace omav::fc {

/// UdpStateInput with stamps moved into the runtime's time base (stamp − t0). Before bind()
/// no sample is delivered (the runtime's t0 is not known yet). One reader thread only.
/// read_latest() is noexcept, non-blocking and allocation-free.
class RuntimeStateInput final : public hal::StateInput {
 public:
  explicit RuntimeStateInput(drivers::udp_state::UdpStateInput& in) noexcept : in_(in) {}
  void bind(const hal::TimeBase& tb) noexcept { tb_ = &tb; }
  bool read_latest(hal::StateMeasurement& out) noexcept override;

 private:
  drivers::udp_state::UdpStateInput& in_;
  const hal::TimeBase* tb_{nullptr};
};

/// The CAN HAL's "now" for a command without a clock read (each clock_gettime is a syscall
/// under User-Mode Linux): the command's stamp is the runtime tick time (release − t0), so
/// stamp + t0 is the tick's CLOCK_MONOTONIC release time. −1 (read the clock) before the
/// runtime's time base exists or for an unstamped command. Real-time safe.
class CommandMonotonicClock final : public drivers::can_hal::CommandClock {
 public:
  std::int64_t now_ns(const hal::ActuatorCommand& cmd) const noexcept override;
  void bind(const hal::TimeBase& tb) noexcept { tb_ = &tb; }

 private:
  const hal::TimeBase* tb_{nullptr};
};

class CanBridge {
 public:
  CanBridge() : state_(udp_) {}
  /// iface empty: cfg.actuators.iface. False with *error set if the interface is missing or
  /// down, the socket cannot be opened or the UDP port cannot be bound.
  bool open(config::CanConfig cfg, const std::string& iface, std::uint16_t state_port, std::string* error,
            std::string* warning);
  /// The HAL: DroneCAN actuator output and the UDP state input (runtime-time stamps).
  hal::ActuatorOutput& actuator_output() noexcept;
  hal::StateInput& state_input() noexcept { return state_; }
  /// After constructing the runtime, before start(): the runtime's time base.
  void bind(const hal::TimeBase& tb) noexcept {
    state_.bind(tb);
    cmd_clock_.bind(tb);
  }
  void close();

  /// Counters and health for runtime.json (non-RT; allocates).
  nlohmann::json summary(std::int64_t now_mono_ns);
  /// One short status line (non-RT).
  std::string status_line(std::int64_t now_mono_ns) const;
  const std::string& iface() const noexcept { return iface_; }

 private:
  runtime::MonotonicClock clock_;
  CommandMonotonicClock cmd_clock_;
  drivers::can_hal::CanHal can_;
  drivers::udp_state::UdpStateInput udp_;
  RuntimeStateInput state_;
  std::string iface_;
};

}  // namespace omav::fc
