#pragma once
// The keys of every section of the project's config (each declared next to its parser:
// vehicle_keys() in vehicle_config.cpp, ...). YamlNode::load_file checks every file against
// all of them, whichever sections the program then reads: a key no parser knows fails in
// every program, a known key of a section this program does not read does not.
#include "app/config/key_schema.hpp"

namespace omav::config {

const KeySchema& config_keys();

}  // namespace omav::config
