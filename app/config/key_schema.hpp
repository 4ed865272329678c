#pragma once
// The keys a configuration accepts, declared as a tree next to each section's parser
// (e.g. vehicle_keys() in vehicle_config.cpp), and the check that refuses every other key when
// the file is loaded: "FILE: vehicle.mass_kgg: unknown key at line 7 (did you mean
// vehicle.mass_kg?)". Only key names are checked here; values and their shapes are the
// parsers' checks. Start-up only.
#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

namespace omav::config {

struct KeySchema;

/// One key of a mapping and what its value may hold.
struct KeyField {
  std::string name;
  std::shared_ptr<const KeySchema> value;
};

/// The keys a mapping also takes when its selector key has this value (geometry type: radial).
struct KeyVariant {
  std::string selector_value;
  std::vector<KeyField> fields;
};

struct KeySchema {
  enum class Kind {
    kValue,  // any value (number, list, matrix, word): the parser checks it
    kMap,    // a mapping with the keys `fields` (+ those of the variant `selector` picks)
    kList,   // a list whose elements follow `element`
    kNamed,  // a mapping with free key names (scenario names) whose values follow `element`
  };
  Kind kind{Kind::kValue};
  std::vector<KeyField> fields;
  std::string selector;
  std::vector<KeyVariant> variants;
  std::shared_ptr<const KeySchema> element;
};

/// Builders, e.g. key("rotor", mapping({value("thrust_coeff_N_s2"), value("drag_coeff_Nm_s2")})).
namespace keys {
KeyField value(const std::string& name);
KeyField key(const std::string& name, KeySchema schema);
KeySchema mapping(std::vector<KeyField> fields);
/// A mapping whose allowed keys depend on the (scalar) value of its key `selector`: `common`
/// always, plus the fields of the matching variant. An unknown selector value allows the keys
/// of every variant (the parser then names the bad selector value).
KeySchema selected_by(const std::string& selector, std::vector<KeyField> common,
                      std::vector<KeyVariant> variants);
KeySchema list_of(KeySchema element);
KeySchema named(KeySchema element);
}  // namespace keys

/// Throws ConfigError for the first key of `doc` that `schema` does not know: unknown (with
/// the closest known key as "did you mean", or the known keys of that mapping), or a key of
/// another variant. Keys are reported with their line; keys at or below `override_path` (a
/// --set that replaced a value) are reported as "in --set" instead.
void check_keys(const YAML::Node& doc, const KeySchema& schema, const std::string& file,
                const std::string& override_path = "");

/// Every key path the schema knows, dotted: `vehicle.rotor`, `vehicle.geometry.units[].spin`,
/// `scenarios.<name>.ramp_s`.
std::vector<std::string> known_paths(const KeySchema& schema);

/// The known path (as known_paths spells it) that a document path such as
/// `scenarios.hover.ramp_s` or `vehicle.geometry.units[3].spin` falls under; "" if none.
std::string known_path_of(const KeySchema& schema, const std::string& doc_path);

/// " (did you mean X?)" for the known key closest to `key` under `parent_path` (a document
/// path, "" for the top level), or " (known keys of PARENT: a, b, ...)" when none is close.
std::string did_you_mean(const KeySchema& schema, const std::string& parent_path, const std::string& key);

/// Optimal-string-alignment edit distance (insert, delete, substitute, swap neighbours),
/// case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace omav::config
