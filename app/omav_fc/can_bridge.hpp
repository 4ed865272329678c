#pragma once
// --hal can for omav_fc (issue 6): actuator output = drivers/can_hal::CanHal (DroneCAN over
// a SocketCAN interface, telemetry health folded into write() when
// can.telemetry.health_fault_fails_write, so silent/erroring ESCs and servos reach the
// runtime's failsafe as actuator write errors), state input = drivers/udp_state::UdpStateInput
// (samples from app/can_plant_emulator, or any sender of state_packet.hpp).
//
// Time bases: the CanHal clock is absolute CLOCK_MONOTONIC (as CanHal requires); the state
// packets are stamped with the sender's CLOCK_MONOTONIC, and the runtime compares stamps with
// its own time (monotonic − FlightRuntime::t0_ns()), so RuntimeStateInput subtracts t0.
//
//   fc::CanBridge can;
//   if (!can.open(cfg, iface, port, &err, &warn)) ... (start-up: allocates, syscalls, thread)
//   can.apply(setup);  fc::FlightRuntime rt(setup);  can.bind(rt);  rt.start(...)
//
// Real-time paths (state_input().read_latest, actuator_output().write) are noexcept, never
// block and never allocate; summary() is for the non-RT telemetry thread.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "app/config/can_config.hpp"
#include "app/omav_fc/flight_runtime.hpp"
#include "drivers/can_hal/can_hal.hpp"
#include "drivers/udp_state/udp_state.hpp"
#include "hal/clock.hpp"

namespace omav::fc {

/// Absolute CLOCK_MONOTONIC (the time base CanHal requires). Real-time safe.
class MonotonicClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override;
};

/// Where the runtime's t = 0 lies on CLOCK_MONOTONIC (valid once the runtime's loops run).
class TimeBase {
 public:
  virtual ~TimeBase() = default;
  virtual std::int64_t t0_ns() const noexcept = 0;
};

/// UdpStateInput with stamps moved into the runtime's time base (stamp − t0). Before bind()
/// no sample is delivered (the runtime's t0 is not known yet). One reader thread only.
/// read_latest() is noexcept, non-blocking and allocation-free.
class RuntimeStateInput final : public hal::StateInput {
 public:
  explicit RuntimeStateInput(drivers::udp_state::UdpStateInput& in) noexcept : in_(in) {}
  void bind(const TimeBase& tb) noexcept { tb_ = &tb; }
  bool read_latest(hal::StateMeasurement& out) noexcept override;

 private:
  drivers::udp_state::UdpStateInput& in_;
  const TimeBase* tb_{nullptr};
};

/// The CAN HAL's "now" for a command without a clock read (each clock_gettime is a syscall
/// under User-Mode Linux): the command's stamp is the runtime tick time (release − t0), so
/// stamp + t0 is the tick's CLOCK_MONOTONIC release time. −1 (read the clock) before the
/// runtime's time base exists or for an unstamped command. Real-time safe.
class CommandMonotonicClock final : public drivers::can_hal::CommandClock {
 public:
  explicit CommandMonotonicClock(const TimeBase& tb) noexcept : tb_(tb) {}
  std::int64_t now_ns(const hal::ActuatorCommand& cmd) const noexcept override;
  void enable() noexcept { enabled_ = true; }

 private:
  const TimeBase& tb_;
  bool enabled_{false};
};

class CanBridge {
 public:
  CanBridge() : state_(udp_) {}
  /// iface empty: cfg.actuators.iface. False with *error set if the interface is missing or
  /// down, the socket cannot be opened or the UDP port cannot be bound.
  bool open(config::CanConfig cfg, const std::string& iface, std::uint16_t state_port, std::string* error,
            std::string* warning);
  /// Point the FlightSetup at the CAN output and UDP state input (no simulated world).
  void apply(FlightSetup& s) noexcept;
  /// After constructing the runtime, before start(): the state time base.
  void bind(const FlightRuntime& rt) noexcept {
    tb_.rt = &rt;
    state_.bind(tb_);
    cmd_clock_.enable();
  }
  void close();

  /// Counters and health for runtime.json (non-RT; allocates).
  nlohmann::json summary(std::int64_t now_mono_ns);
  /// One short status line (non-RT).
  std::string status_line(std::int64_t now_mono_ns) const;
  const std::string& iface() const noexcept { return iface_; }

 private:
  struct RuntimeTimeBase final : TimeBase {
    const FlightRuntime* rt{nullptr};
    std::int64_t t0_ns() const noexcept override { return rt->t0_ns(); }
  };
  MonotonicClock clock_;
  RuntimeTimeBase tb_;
  CommandMonotonicClock cmd_clock_{tb_};
  drivers::can_hal::CanHal can_;
  drivers::udp_state::UdpStateInput udp_;
  RuntimeStateInput state_;
  std::string iface_;
};

}  // namespace omav::fc
