#pragma once
// `scenarios:` section → the reference trajectory and duration of a named scenario.
#include <memory>
#include <string>
#include <vector>

#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/reference/reference.hpp"

namespace omav::config {

struct Scenario {
  std::string name;
  double duration_s{0.0};
  std::unique_ptr<Reference> reference;  // built at start-up, evaluated allocation-free
};

/// Names of the scenarios in the file.
std::vector<std::string> scenario_names(const YamlNode& root);
Scenario parse_scenario(const YamlNode& root, const std::string& name);
/// The scenario's own config overrides, `scenarios.<name>.set: ["key.path=value", ...]` (e.g.
/// hover-90's wider force box), in the form of --set; [] if it has none or does not exist.
/// The binaries apply them (YamlNode::set_override) before the command line's --set, so those
/// win. A `scenarios.` key in the list is refused (a scenario does not rewrite scenarios).
std::vector<std::string> scenario_overrides(const YamlNode& root, const std::string& name);
/// The keys of `scenarios:` (config_keys.hpp), declared next to the parser.
KeyField scenario_keys();

}  // namespace omav::config
