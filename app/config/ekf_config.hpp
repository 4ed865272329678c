#pragma once
// `ekf:` section → DisturbanceEkfParams (the disturbance observer of paper section III-C).
// Angles are given in degrees in the file and converted to radians here.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/estimation/ekf_params.hpp"

namespace omav::config {

/// Throws ConfigError naming the key for a missing, non-numeric or out-of-range value.
DisturbanceEkfParams parse_ekf(const YamlNode& root);
/// The keys of `ekf:` (config_keys.hpp), declared next to the parser.
KeyField ekf_keys();

}  // namespace omav::config
