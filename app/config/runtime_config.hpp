#pragma once
// `runtime:` section → the onboard runtime's rates, real-time thread attributes and failsafe
// thresholds (app/runtime/runtime_params.hpp). Start-up only; errors are ConfigError.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "app/runtime/runtime_params.hpp"

namespace omav::config {

runtime::RuntimeParams parse_runtime(const YamlNode& root);
/// The keys of `runtime:` (config_keys.hpp), declared next to the parser.
KeyField runtime_keys();

}  // namespace omav::config
