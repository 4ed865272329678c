#pragma once
// Configuration of the CAN actuator HAL (parsed from config/omav.yaml `can:` by
// app/config/can_config.*). Plain data, fixed sizes.
#include <array>
#include <cstdint>
#include <string>

#include "core/allocation/platform_geometry.hpp"

namespace omav::drivers::can_hal {

struct CanActuatorParams {
  std::string iface{"vcan0"};
  std::uint8_t node_id{100};         // our DroneCAN node id (1..127)
  std::uint8_t esc_priority{4};      // RawCommand
  std::uint8_t servo_priority{5};    // ArrayCommand
  std::uint8_t status_priority{20};  // NodeStatus
  int sndbuf_bytes{4096};

  // ESCs: rotor r (unit-major order of hal::ActuatorCommand) -> RawCommand slot esc_index[r],
  // sign direction[r] (+1/-1; a negative raw command asks the ESC for reverse rotation).
  int n_rotors{12};
  int n_esc_slots{12};  // RawCommand length (max esc_index + 1)
  std::array<int, kMaxRotors> esc_index{};
  std::array<int, kMaxRotors> direction{};
  // Rotor speed -> raw command: 0 for ω ≤ 0 (or disarmed); otherwise linear from
  // (speed_min_rad_s, raw_min) to (speed_max_rad_s, raw_max), clamped to [raw_min, raw_max].
  double speed_min_rad_s{0.0};
  double speed_max_rad_s{1000.0};
  int raw_min{0};
  int raw_max{8191};

  // Servos: tilt unit u -> actuator id actuator_id[u]; position command [rad] =
  // servo_sign[u] * tilt_rad + servo_offset_rad[u].
  int n_servos{6};
  std::array<int, kMaxTiltUnits> actuator_id{};
  std::array<int, kMaxTiltUnits> servo_sign{};
  std::array<double, kMaxTiltUnits> servo_offset_rad{};

  // Telemetry health.
  bool telemetry_required{true};     // false: silence is not a fault (ESCs without telemetry)
  double esc_timeout_s{0.1};         // esc.Status older than this: fault
  double servo_timeout_s{0.1};       // actuator.Status older than this: fault
  std::uint32_t esc_error_limit{10}; // error_count rise since the first report above this: fault
  double tilt_error_limit_rad{0.2};  // |commanded - reported| above this ...
  double tilt_error_time_s{0.5};     // ... for longer than this: fault
  double node_status_period_s{1.0};
  bool health_fault_fails_write{true};  // write() returns kBusError while health is faulty
};

}  // namespace omav::drivers::can_hal
