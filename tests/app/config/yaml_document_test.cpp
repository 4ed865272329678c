// Issue 15 item 4: duplicate keys (yaml-cpp silently keeps the first) and oversized files are
// refused when a config is loaded, naming the file, the key and both lines (or the size).
#include "app/config/yaml_document.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "app/config/yaml_reader.hpp"
#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

const std::string kShipped = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string shipped_text() {
  std::ifstream f(kShipped);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

int line_of(const std::string& text, const std::string& needle, std::size_t from = 0) {
  const auto i = text.find(needle, from);
  EXPECT_NE(i, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
}

std::string load_error(const std::string& text) {
  try {
    YamlNode::load_string(text, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string temp_dir() {
  const std::string d = std::string(OMAV_BINARY_DIR) + "/yaml_document_test";
  std::filesystem::create_directories(d);
  return d;
}

using test::replace;

TEST(YamlDocument, ADuplicateKeyNamesTheKeyAndBothLines) {
  // yaml-cpp would keep mass_kg: 4.5 and ignore the second one silently.
  const std::string t = replace(shipped_text(), "  gravity_m_s2: 9.81\n", "  gravity_m_s2: 9.81\n  mass_kg: 0.5\n");
  const int first = line_of(t, "  mass_kg: 4.5"), second = line_of(t, "  mass_kg: 0.5");
  EXPECT_EQ(second, first + 3);
  EXPECT_EQ(load_error(t), "test.yaml: vehicle.mass_kg: duplicate key (lines " + std::to_string(first) + " and " +
                               std::to_string(second) + "; give each key once)");
}

TEST(YamlDocument, DuplicateSectionsAndDuplicatesInFlowMappingsAreFound) {
  const std::string t = shipped_text() + "\npd:\n  kp_pos_1_s2: [1, 1, 1]\n";
  EXPECT_EQ(load_error(t), "test.yaml: pd: duplicate key (lines " + std::to_string(line_of(t, "\npd:") + 1) + " and " +
                               std::to_string(line_of(t, "\npd:", t.find("\npd:") + 1) + 1) + "; give each key once)");
  const std::string f = replace(shipped_text(), "{esc: 4, servo: 5,", "{esc: 4, esc: 5,");
  EXPECT_NE(load_error(f).find("test.yaml: can.priorities.esc: duplicate key"), std::string::npos) << load_error(f);
  // Inside a list element.
  const std::string l = "vehicle:\n  geometry:\n    units:\n      - {rotors: 1, rotors: 2}\n";
  EXPECT_EQ(load_error(l), "test.yaml: vehicle.geometry.units[0].rotors: duplicate key (lines 4 and 4; give each key once)");
}

TEST(YamlDocument, AFiftyMegabyteFileIsRefusedBeforeParsingAndFast) {
  // The 50 MB unused list of the issue took yaml-cpp 107 s and 4.8 GB.
  const std::string path = temp_dir() + "/big.yaml";
  {
    std::ofstream f(path);
    f << shipped_text() << "unused: [";
    const std::string chunk(1 << 20, '0');
    std::string row;
    for (std::size_t i = 0; i < chunk.size() / 2; ++i) row += "0,";
    for (int i = 0; i < 50; ++i) f << row;
    f << "0]\n";
  }
  const auto bytes = std::filesystem::file_size(path);
  ASSERT_GT(bytes, 50u << 20);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    YamlNode::load_file(path);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": (file): expected a config file of at most 1 MiB (1048576 bytes), got " +
                                         std::to_string(bytes) + " bytes");
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 0.5);
  std::filesystem::remove(path);
}

TEST(YamlDocument, TheLimitIsOneMebibyteExactly) {
  const std::string path = temp_dir() + "/limit.yaml";
  std::string text = shipped_text() + "#";
  text += std::string(1048576 - text.size() - 1, 'x') + "\n";
  ASSERT_EQ(text.size(), 1048576u);
  std::ofstream(path) << text;
  EXPECT_NO_THROW(YamlNode::load_file(path));
  std::ofstream(path) << text << "\n";
  EXPECT_THROW(YamlNode::load_file(path), ConfigError);
  EXPECT_NO_THROW(YamlNode::load_string(text, "test.yaml"));
  EXPECT_NE(load_error(text + "\n").find("test.yaml: (file): expected a config file of at most 1 MiB"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(YamlDocument, AStreamIsReadOnlyUpToTheLimit) {
  // A FIFO has no size to stat: the bounded read refuses it after 1 MiB + 1 byte.
  const std::string path = temp_dir() + "/fifo.yaml";
  std::filesystem::remove(path);
  ASSERT_EQ(std::system(("mkfifo " + path).c_str()), 0);
  const std::string writer = "(yes 'a: 1' | head -c 3000000 > " + path + " &)";
  ASSERT_EQ(std::system(writer.c_str()), 0);
  try {
    YamlNode::load_file(path);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 1 MiB (1048576 bytes), got 1048577 bytes or more"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(YamlDocument, ARecursiveAliasOrAnAliasBombEndsWithAnError) {
  // yaml-cpp builds a cycle for a recursive alias; expanding it must not hang.
  EXPECT_NE(load_error("vehicle:\n  mass_kg: &m [1, *m]\n").find("levels of nesting"), std::string::npos);
  // 10 levels of 10 aliases: 10^10 values when expanded, from a 300-byte file.
  std::string bomb = "sim:\n  noise:\n    position_m: &a0 [0,0,0,0,0,0,0,0,0,0]\n";
  for (int i = 1; i <= 10; ++i) {
    bomb += "    p" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int j = 0; j < 10; ++j) bomb += std::string(j ? "," : "") + "*a" + std::to_string(i - 1);
    bomb += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(load_error(bomb).find("expected at most 1000000 values (aliases expanded)"), std::string::npos)
      << load_error(bomb);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(YamlDocument, ASyntaxErrorInATextNamesTheLine) {
  EXPECT_EQ(load_error("vehicle:\n  mass_kg: [1, 2\n"), "test.yaml: (syntax): expected valid YAML (line 3, column 1: end of sequence flow not found)");
}

}  // namespace
}  // namespace omav::config
