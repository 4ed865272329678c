#pragma once
// `sim:` section → the simulated plant's parameters.
#include "app/config/vehicle_config.hpp"
#include "sim_hal/plant/plant_params.hpp"

namespace omav::config {

/// disturbances=false: no external disturbance and no model mismatch (`--disturbance off`);
/// actuator dynamics and sensor noise stay.
sim::PlantParams parse_sim(const YamlNode& root, const VehicleConfig& vehicle, bool disturbances);

}  // namespace omav::config
