#pragma once
// `runtime:` section → the onboard runtime's rates, real-time thread attributes and failsafe
// thresholds (app/runtime/runtime_params.hpp). Start-up only; errors are ConfigError.
#include "app/config/yaml_reader.hpp"
#include "app/runtime/runtime_params.hpp"

namespace omav::config {

runtime::RuntimeParams parse_runtime(const YamlNode& root);

}  // namespace omav::config
