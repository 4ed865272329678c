#pragma once
// Typed, validated access to a YAML document, used once at start-up. Every failure throws a
// ConfigError naming the file, the full dotted key and what was expected.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "app/config/config_error.hpp"

namespace omav::config {

/// A node together with its file and dotted path, for error messages.
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  /// Load a file; a missing file or a YAML syntax error is a ConfigError.
  static YamlNode load_file(const std::string& file);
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
  /// The key must already exist, so a typo is an error rather than a silent no-op.
  /// Start-up only; throws ConfigError naming the file and the key.
  void set_override(const std::string& assignment);

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  std::string key_path(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }

 private:
  YAML::Node required(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace omav::config
