#pragma once
// `pd:` section → PD baseline gains.
#include "app/config/yaml_reader.hpp"
#include "core/control/pd_controller.hpp"

namespace omav::config {

PdGains parse_pd(const YamlNode& root);

}  // namespace omav::config
