#pragma once
// Errors raised while parsing configuration at start-up (never after arming).
#include <stdexcept>
#include <string>

namespace omav::config {

/// "FILE: KEY: expected WHAT" — names the file, the dotted key and what was expected.
/// Problems that are not a bad value (an unknown or duplicate key) read "FILE: KEY: PROBLEM"
/// (ConfigError::problem), e.g. "omav.yaml: vehicle.mass_kgg: unknown key at line 7 (...)".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& expected)
      : ConfigError(file, key, "expected " + expected, Raw{}) {}

  static ConfigError problem(const std::string& file, const std::string& key, const std::string& what) {
    return ConfigError(file, key, what, Raw{});
  }

  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }

 private:
  struct Raw {};
  ConfigError(const std::string& file, const std::string& key, const std::string& text, Raw)
      : std::runtime_error(file + ": " + key + ": " + text), file_(file), key_(key) {}

  std::string file_;
  std::string key_;
};

}  // namespace omav::config
