#pragma once
// Typed, validated access to a YAML document, used once at start-up. Every failure throws a
// ConfigError naming the file, the full dotted key and what was expected. Loading refuses
// files over 1 MiB, duplicate keys and keys no section's parser knows (yaml_document.hpp,
// config_keys.hpp).
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/config/config_error.hpp"

namespace omav::config {

/// A node together with its file and dotted path, for error messages.
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)),
        asked_(std::make_shared<std::set<std::string>>()) {}

  /// Load a file; a missing or oversized file, a YAML syntax error, a duplicate key or a key
  /// that no section of config_keys() knows is a ConfigError naming the file and the key.
  static YamlNode load_file(const std::string& file);
  /// The same checks on a text (named `name` in errors).
  static YamlNode load_string(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  YamlNode child(const std::string& key) const;          // required mapping/sequence
  YamlNode at(std::size_t i) const;                      // sequence element
  std::size_t size() const;                              // sequence length (must be a sequence)
  bool is_sequence() const { return node_.IsSequence(); }

  double number(const std::string& key) const;                       // any finite number
  double positive(const std::string& key) const;                     // > 0
  double non_negative(const std::string& key) const;                 // >= 0
  double in_range(const std::string& key, double lo, double hi) const;
  int integer(const std::string& key, int lo, int hi) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  std::string one_of(const std::string& key, const std::vector<std::string>& choices) const;

  Eigen::Vector3d vec3(const std::string& key) const;
  /// Fixed-length list of numbers, each >= lo.
  std::vector<double> numbers(const std::string& key, std::size_t n, double lo) const;
  /// A 3x3 matrix given as [a, b, c] (diagonal) or as 3 rows of 3.
  Eigen::Matrix3d mat3(const std::string& key) const;

  /// Optional with default.
  double number_or(const std::string& key, double dflt) const;
  bool boolean_or(const std::string& key, bool dflt) const;

  /// Command-line override "a.b.c=VALUE" (VALUE parsed as YAML, e.g. 3.0 or [1, 2, 3]).
  /// The key must already exist, so a typo is an error rather than a silent no-op (with a
  /// "did you mean"); the document is checked again as at load (no unknown or duplicate key
  /// inside VALUE, none made unknown by a new geometry/scenario type). Start-up only; throws
  /// ConfigError naming the file and the key.
  void set_override(const std::string& assignment);

  /// Every dotted key the parsers asked for so far through this node or any node derived
  /// from it (read, or tested with has()); for the test that config_keys() matches the parsers.
  std::vector<std::string> keys_asked() const { return {asked_->begin(), asked_->end()}; }

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }

 private:
  YamlNode(YAML::Node node, std::string file, std::string path, std::shared_ptr<std::set<std::string>> asked)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), asked_(std::move(asked)) {}
  static YamlNode checked(const YAML::Node& doc, const std::string& name);
  YAML::Node required(const std::string& key) const;
  void ask(const std::string& key) const { asked_->insert(key_path(key)); }
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> asked_;  // shared by a document's nodes
};

}  // namespace omav::config
