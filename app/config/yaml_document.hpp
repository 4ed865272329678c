#pragma once
// Reading a config file into a YAML tree, with the limits every config obeys whatever program
// reads it: at most kMaxConfigBytes (checked before anything is read or parsed), no key twice
// in one mapping (yaml-cpp would silently keep the first), bounded nesting and a bounded
// number of values (a recursive or exponential alias cannot hang the check). Start-up only;
// every failure is a ConfigError naming the file.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

namespace omav::config {

/// The shipped config is ~12 kB; 1 MiB leaves room for long scenario lists while a stray
/// data file (the 50 MB list of issue 15: 107 s, 4.8 GB in yaml-cpp) is refused at once.
constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;
constexpr int kMaxConfigDepth = 32;
/// Values visited with aliases expanded; 1 MiB of plain YAML holds at most ~0.5 M values.
constexpr std::size_t kMaxConfigValues = 1000000;

/// The file's text; a missing/unreadable file, a directory or one over kMaxConfigBytes is a
/// ConfigError naming the file (key "(file)") and the limit.
std::string read_config_text(const std::string& file);

/// Parses `text` (from `name`); a syntax error names the line and column, a text over
/// kMaxConfigBytes is refused before parsing.
YAML::Node parse_config_text(const std::string& text, const std::string& name);

/// Throws ConfigError "NAME: a.b.c: duplicate key (lines 7 and 9)" for a key given twice in a
/// mapping, and for nesting or value counts above the limits. `label` (e.g. "--set KEY")
/// replaces the line numbers when the tree came from a command-line value.
void check_document(const YAML::Node& doc, const std::string& name, const std::string& path = "",
                    const std::string& label = "");

}  // namespace omav::config
