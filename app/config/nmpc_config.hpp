#pragma once
// `nmpc:` section → omav::nmpc::NmpcParams (horizon, weights Q/R of eq. 11-12, bounds of
// eq. 14-15, solver options, how the result is applied). Start-up only; throws ConfigError
// "FILE: KEY: expected ..." on any bad value.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/control/wrench_limits.hpp"
#include "core/nmpc/nmpc_params.hpp"

namespace omav::config {

/// `vehicle_limits` (vehicle.wrench_limits) are the defaults of the force/torque bounds when
/// the section does not override them (e.g. the laterally bounded run of paper Fig. 10).
nmpc::NmpcParams parse_nmpc(const YamlNode& root, const WrenchLimits& vehicle_limits);
/// The keys of `nmpc:` (config_keys.hpp), declared next to the parser.
KeyField nmpc_keys();

}  // namespace omav::config
