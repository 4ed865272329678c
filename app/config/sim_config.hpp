#pragma once
// `sim:` section → the simulated plant's parameters.
#include "app/config/key_schema.hpp"
#include "app/config/vehicle_config.hpp"
#include "sim_hal/plant/plant_params.hpp"

namespace omav::config {

/// disturbances=false: no external disturbance and no model mismatch (`--disturbance off`);
/// actuator dynamics and sensor noise stay.
sim::PlantParams parse_sim(const YamlNode& root, const VehicleConfig& vehicle, bool disturbances);
/// The keys of `sim:` (config_keys.hpp), declared next to the parser.
KeyField sim_keys();

}  // namespace omav::config
