#pragma once
// HAL: actuator output. Implemented by drivers (CAN ESCs and servos) and sim_hal (the plant).
// write() is called from the 200 Hz allocation thread: noexcept, non-blocking, no heap.
#include <array>
#include <cstdint>

#include "core/allocation/platform_geometry.hpp"

namespace omav::hal {

struct ActuatorCommand {
  std::int64_t stamp_ns{0};
  bool armed{false};          // false: every rotor commanded to zero, servos hold
  int n_units{0};
  int n_rotors{0};
  std::array<double, kMaxTiltUnits> tilt_rad{};            // per tilt unit, continuous
  std::array<double, kMaxRotors> rotor_speed_rad_s{};      // per rotor, unit-major order
};

enum class OutputStatus : std::uint8_t { kOk = 0, kDropped, kBusError, kNotReady };

class ActuatorOutput {
 public:
  virtual ~ActuatorOutput() = default;
  /// Send one command. Never blocks; a command that cannot be sent is counted and reported.
  virtual OutputStatus write(const ActuatorCommand& cmd) noexcept = 0;
};

}  // namespace omav::hal
