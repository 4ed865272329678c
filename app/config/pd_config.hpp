#pragma once
// `pd:` section → PD baseline gains.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/control/pd_controller.hpp"

namespace omav::config {

PdGains parse_pd(const YamlNode& root);
/// The keys of `pd:` (config_keys.hpp), declared next to the parser.
KeyField pd_keys();

}  // namespace omav::config
