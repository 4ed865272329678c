#pragma once
// Helpers for the configuration tests: edit a YAML text and expect a ConfigError that names
// the file, the key and what was expected.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>

#include "app/config/config_error.hpp"
#include "app/config/yaml_reader.hpp"

namespace omav::test {

/// `s` with the first occurrence of `from` replaced by `to` (a test failure if absent).
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  if (i == std::string::npos) return s;
  return s.replace(i, from.size(), to);
}

/// `text` with the first line matching the regex `pattern` replaced by `line`.
inline std::string edit_line(const std::string& text, const std::string& pattern, const std::string& line) {
  std::regex re(pattern);
  std::string out, l;
  std::istringstream in(text);
  bool done = false;
  while (std::getline(in, l)) {
    if (!done && std::regex_search(l, re)) {
      out += line + "\n";
      done = true;
    } else {
      out += l + "\n";
    }
  }
  EXPECT_TRUE(done) << "pattern not found: " << pattern;
  return out;
}

/// Parses `yaml` (named test.yaml) with `parse` and expects a ConfigError for `key` whose
/// message is "test.yaml: KEY: expected ..." and contains `expected`.
/// An empty `expected` is refused: every error test states what the message must say.
template <class Parse>
void expect_config_error(Parse parse, const std::string& yaml, const std::string& key,
                         const std::string& expected) {
  if (expected.empty()) {
    ADD_FAILURE() << "expect_config_error for " << key << ": give the expected message text";
    return;
  }
  try {
    parse(config::YamlNode::load_string(yaml, "test.yaml"));
    ADD_FAILURE() << "no error for " << key;
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.file(), "test.yaml") << msg;
    EXPECT_EQ(e.key(), key) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("test.yaml: " + key + ": expected ", 0), 0u) << msg;
  }
}

}  // namespace omav::test
