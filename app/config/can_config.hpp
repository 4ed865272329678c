#pragma once
// `can:` section → the CAN actuator HAL's parameters (drivers/can_hal/can_actuator_params.hpp):
// interface, DroneCAN node id and priorities, ESC slots/directions and the rotor-speed →
// raw-command map, servo actuator ids/signs/offsets, telemetry health thresholds.
// Start-up only; every error is a ConfigError naming the file and key.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "drivers/can_hal/can_actuator_params.hpp"
#include "drivers/udp_state/udp_state.hpp"

namespace omav::config {

struct CanConfig {
  drivers::can_hal::CanActuatorParams actuators;
  int rx_fifo_priority{0};  // receive thread SCHED_FIFO priority, 0 = SCHED_OTHER
  drivers::udp_state::UdpStateParams state_input;
};

CanConfig parse_can(const YamlNode& root);
/// The keys of `can:` (config_keys.hpp), declared next to the parser.
KeyField can_keys();

}  // namespace omav::config
