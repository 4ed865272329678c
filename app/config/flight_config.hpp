#pragma once
// `flight:` section → the flight modes' numbers (app/flight/mode_params.hpp; behaviour in
// app/flight/mode_machine.hpp, docs/flight-modes.md): plan margin and durations, takeoff, land,
// touchdown, pre-arm and degraded-state rules. The plan bounds are the NMPC's own (eq. 14-15,
// nmpc::reference_bounds of the parsed `nmpc:`), passed in. Start-up only; every error is a
// ConfigError naming the file and key.
#include "app/config/key_schema.hpp"
#include "app/config/yaml_reader.hpp"
#include "app/flight/mode_params.hpp"

namespace omav::config {

flight::ModeParams parse_flight(const YamlNode& root, const WrenchBounds& nmpc_bounds);
/// The keys of `flight:` (config_keys.hpp), declared next to the parser.
KeyField flight_keys();

}  // namespace omav::config
