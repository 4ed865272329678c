#pragma once
// omav_fc's ROS 2 / DDS wiring into the flight (issue 13; docs/ros2-wire.md "In omav_fc"): the
// DDS node's hooks onto the command-mode handlers (operator_handlers.hpp) and the runtime's
// output and horizon views, dds_compose's node and mocap, and with --state dds the odometry
// as the allocation thread's state input and the NMPC's horizon for predicted_path.
#include "app/config/yaml_reader.hpp"
#include "app/omav_fc/fc_flight.hpp"

namespace omav::fc {

/// configure(): after the HAL (f.world or f.can) is built, before the FlightRuntime. Returns 0,
/// or 2 with the reason printed (`dds:` asks for what this build cannot do).
int compose_flight_dds(const Options& o, const config::YamlNode& root, Flight& f, FlightSetup& setup);

}  // namespace omav::fc
