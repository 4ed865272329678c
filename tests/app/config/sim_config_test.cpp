// `sim.ground` of the `sim:` section: parsed into PlantParams::ground, strict like every key.
#include "app/config/sim_config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "app/config/vehicle_config.hpp"
#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

const std::string kShipped = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string shipped_text() {
  std::ifstream f(kShipped);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

sim::PlantParams parse(const YamlNode& root) { return parse_sim(root, parse_vehicle(root), true); }

// The ground block of the shipped file, replaced by `block` (the four keys at 4 spaces).
std::string with_ground(const std::string& block) {
  const std::string t = shipped_text();
  const auto a = t.find("  ground:\n");
  EXPECT_NE(a, std::string::npos);
  const auto b = t.find("    start_yaw_rad:", a);
  const auto e = t.find('\n', b) + 1;
  return t.substr(0, a) + "  ground:\n" + block + t.substr(e);
}

TEST(SimGroundConfig, ShippedGroundIsAtZeroAndDisabled) {
  const sim::PlantParams p = parse(YamlNode::load_file(kShipped));
  EXPECT_EQ(p.ground.z_m, 0.0);
  EXPECT_EQ(p.ground.start_x_m, 0.0);
  EXPECT_EQ(p.ground.start_y_m, 0.0);
  EXPECT_EQ(p.ground.start_yaw_rad, 0.0);
  EXPECT_FALSE(p.ground.enabled);  // the composer turns it on; no key does
}

TEST(SimGroundConfig, KeysParseIntoThePlantParameters) {
  const std::string t = with_ground(
      "    z_m: 0.12\n    start_x_m: 1.5\n    start_y_m: -2.25\n    start_yaw_rad: 0.7\n");
  const sim::PlantParams p = parse(YamlNode::load_string(t, "test.yaml"));
  EXPECT_EQ(p.ground.z_m, 0.12);
  EXPECT_EQ(p.ground.start_x_m, 1.5);
  EXPECT_EQ(p.ground.start_y_m, -2.25);
  EXPECT_EQ(p.ground.start_yaw_rad, 0.7);
  EXPECT_FALSE(p.ground.enabled);
  // Read with --disturbance off as well (the ground is not a disturbance).
  EXPECT_EQ(parse_sim(YamlNode::load_string(t, "test.yaml"), parse_vehicle(YamlNode::load_string(t, "t")), false)
                .ground.z_m,
            0.12);
}

TEST(SimGroundConfig, NonFiniteValuesAreRefusedNamingTheKey) {
  test::expect_config_error(parse, with_ground("    z_m: .nan\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 0\n"),
                            "sim.ground.z_m", "a finite number");
  test::expect_config_error(parse, with_ground("    z_m: 0\n    start_x_m: .inf\n    start_y_m: 0\n    start_yaw_rad: 0\n"),
                            "sim.ground.start_x_m", "a finite number");
  test::expect_config_error(parse, with_ground("    z_m: 0\n    start_x_m: 0\n    start_y_m: -.inf\n    start_yaw_rad: 0\n"),
                            "sim.ground.start_y_m", "a finite number");
  test::expect_config_error(parse, with_ground("    z_m: 0\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: east\n"),
                            "sim.ground.start_yaw_rad", "a finite number");
}

TEST(SimGroundConfig, OutOfRangeAndMissingValuesAreRefused) {
  test::expect_config_error(parse, with_ground("    z_m: 120.0e3\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 0\n"),
                            "sim.ground.z_m", "a number in [-1000, 1000]");
  test::expect_config_error(parse, with_ground("    z_m: 0\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 90\n"),
                            "sim.ground.start_yaw_rad", "a number in [-6.28319, 6.28319]");
  test::expect_config_error(parse, with_ground("    z_m: 0\n    start_x_m: 0\n    start_yaw_rad: 0\n"),
                            "sim.ground.start_y_m", "key is missing");
}

// Unknown and duplicate keys fail at load, naming the file, the key and its line.
TEST(SimGroundConfig, UnknownAndDuplicateKeysUnderGroundAreErrors) {
  const std::string unknown =
      with_ground("    z_m: 0\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 0\n    enabled: true\n");
  try {
    YamlNode::load_string(unknown, "test.yaml");
    ADD_FAILURE() << "no error for sim.ground.enabled";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_EQ(e.key(), "sim.ground.enabled");
    EXPECT_EQ(std::string(e.what()).rfind("test.yaml: sim.ground.enabled: unknown key at line ", 0), 0u) << e.what();
  }
  const std::string typo = with_ground("    z: 0\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 0\n");
  try {
    YamlNode::load_string(typo, "test.yaml");
    ADD_FAILURE() << "no error for sim.ground.z";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.ground.z");
    EXPECT_NE(std::string(e.what()).find("did you mean sim.ground.z_m?"), std::string::npos) << e.what();
  }
  const std::string dup = with_ground("    z_m: 0\n    z_m: 0.1\n    start_x_m: 0\n    start_y_m: 0\n    start_yaw_rad: 0\n");
  try {
    YamlNode::load_string(dup, "test.yaml");
    ADD_FAILURE() << "no error for the duplicate sim.ground.z_m";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.ground.z_m");
    EXPECT_NE(std::string(e.what()).find("duplicate key"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace omav::config
