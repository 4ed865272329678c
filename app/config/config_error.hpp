#pragma once
// Errors raised while parsing configuration at start-up (never after arming).
#include <stdexcept>
#include <string>

namespace omav::config {

/// "FILE: KEY: expected WHAT" — names the file, the dotted key and what was expected.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& expected)
      : std::runtime_error(file + ": " + key + ": expected " + expected),
        file_(file), key_(key) {}
  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  std::string key_;
};

}  // namespace omav::config
