// Issue 15 item 4: a config key that no parser understands is an error at load, naming the
// file, the full key path and its line, with the closest known key as "did you mean".
#include "app/config/config_keys.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "app/config/can_config.hpp"
#include "app/config/ekf_config.hpp"
#include "app/config/flight_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/dds_config.hpp"
#include "app/config/operator_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

const std::string kShipped = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string shipped_text() {
  std::ifstream f(kShipped);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// 1-based line of the first occurrence of `needle` (counted independently of yaml-cpp).
int line_of(const std::string& text, const std::string& needle) {
  const auto i = text.find(needle);
  EXPECT_NE(i, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
}

struct Caught {
  std::string key, what;
};

Caught load_error(const std::string& text) {
  try {
    YamlNode::load_string(text, "test.yaml");
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "test.yaml");
    return {e.key(), e.what()};
  }
  return {"(no error)", "(no error)"};
}

using test::replace;

TEST(ConfigKeys, TheShippedConfigHasNoUnknownKey) { EXPECT_NO_THROW(YamlNode::load_file(kShipped)); }

TEST(ConfigKeys, AMisspelledKeyNamesFileKeyLineAndTheClosestKey) {
  const std::string t = replace(shipped_text(), "  mass_kg: 4.5", "  mass_kgg: 4.5");
  const Caught c = load_error(t);
  EXPECT_EQ(c.key, "vehicle.mass_kgg");
  EXPECT_EQ(c.what, "test.yaml: vehicle.mass_kgg: unknown key at line " + std::to_string(line_of(t, "mass_kgg")) +
                        " (did you mean vehicle.mass_kg?)");
}

TEST(ConfigKeys, SwappedLettersAndAMissingUnitSuffixAreSuggested) {
  const Caught s = load_error(replace(shipped_text(), "arm_length_m:", "arm_lenght_m:"));
  EXPECT_NE(s.what.find("(did you mean vehicle.geometry.arm_length_m?)"), std::string::npos) << s.what;
  const Caught c = load_error(replace(shipped_text(), "  mass_kg: 4.5", "  mass: 4.5"));
  EXPECT_EQ(c.key, "vehicle.mass");
  EXPECT_NE(c.what.find("(did you mean vehicle.mass_kg?)"), std::string::npos) << c.what;
}

TEST(ConfigKeys, AKeyInTheWrongSectionPointsToWhereItBelongs) {
  const Caught c = load_error(replace(shipped_text(), "  gravity_m_s2: 9.81", "  gravity_m_s2: 9.81\n  thrust_coeff_N_s2: 1e-5"));
  EXPECT_EQ(c.key, "vehicle.thrust_coeff_N_s2");
  EXPECT_NE(c.what.find("(did you mean vehicle.rotor.thrust_coeff_N_s2? that is where this key belongs)"),
            std::string::npos)
      << c.what;
}

TEST(ConfigKeys, AKeyFarFromEveryKnownOneListsTheKnownKeys) {
  const Caught c = load_error(replace(shipped_text(), "  rotor:\n", "  rotor:\n    colour: red\n"));
  EXPECT_EQ(c.key, "vehicle.rotor.colour");
  EXPECT_NE(c.what.find("(known keys of vehicle.rotor: thrust_coeff_N_s2, drag_coeff_Nm_s2, speed_min_rad_s, "
                        "speed_max_rad_s)"),
            std::string::npos)
      << c.what;
}

TEST(ConfigKeys, ABogusSectionIsRefused) {
  const std::string t = shipped_text() + "\nbogus:\n  anything: 1\n";
  const Caught c = load_error(t);
  EXPECT_EQ(c.key, "bogus");
  EXPECT_EQ(c.what, "test.yaml: bogus: unknown section at line " + std::to_string(line_of(t, "bogus:")) +
                        " (known sections: vehicle, pd, sim, scenarios, runtime, can, ekf, nmpc, operator, flight, dds)");
  EXPECT_NE(load_error("vehicel:\n  mass_kg: 4.5\n").what.find("(did you mean vehicle?)"), std::string::npos);
}

TEST(ConfigKeys, KeysOfTheOtherGeometryOrScenarioTypeAreRefused) {
  // A radial geometry does not read `units`; a step scenario does not read `ramp_s`.
  const Caught g = load_error(replace(shipped_text(), "    arms: 6\n", "    arms: 6\n    units: []\n"));
  EXPECT_EQ(g.key, "vehicle.geometry.units");
  EXPECT_NE(g.what.find("unknown key for type: radial"), std::string::npos) << g.what;
  EXPECT_NE(g.what.find("(a key of type: explicit)"), std::string::npos) << g.what;
  const Caught s = load_error(replace(shipped_text(), "    type: step\n", "    type: step\n    ramp_s: 1.0\n"));
  EXPECT_EQ(s.key, "scenarios.step.ramp_s");
  EXPECT_NE(s.what.find("unknown key for type: step"), std::string::npos) << s.what;
}

TEST(ConfigKeys, KeysInsideListsAndFlowMappingsAreChecked) {
  const Caught l = load_error(
      "vehicle:\n  geometry:\n    type: explicit\n    units:\n      - {position_m: [0, 0, 0], rotors: 1}\n"
      "      - {position_m: [0, 0, 0], rotorz: 1}\n");
  EXPECT_EQ(l.key, "vehicle.geometry.units[1].rotorz");
  EXPECT_NE(l.what.find("at line 6 (did you mean vehicle.geometry.units[1].rotors?)"), std::string::npos) << l.what;
  const Caught f = load_error(replace(shipped_text(), "{fifo: true, priority: 80,", "{fifo: true, prio: 80,"));
  EXPECT_EQ(f.key, "runtime.threads.allocation.prio");
}

TEST(ConfigKeys, EveryScenarioIsAMappingEvenWhenNotChosen) {
  const Caught c = load_error("scenarios:\n  hover:\n    type: step\n  spin: 3\n");
  EXPECT_EQ(c.key, "scenarios.spin");
  EXPECT_EQ(c.what, "test.yaml: scenarios.spin: expected a mapping of keys at line 4 (every entry of scenarios is one)");
}

TEST(ConfigKeys, AProgramReadingOneSectionRefusesAnUnknownKeyAnywhereButNotAKnownOne) {
  // A CAN-only tool (can_hil, omav_can) gets the whole file: runtime/vehicle are known keys it
  // does not read (fine); a key that no parser knows, even in a section it does not read, fails.
  const std::string dir = std::string(OMAV_BINARY_DIR) + "/config_keys_test";
  std::filesystem::create_directories(dir);
  const std::string good = dir + "/good.yaml", bad = dir + "/bad.yaml";
  std::ofstream(good) << shipped_text();
  std::ofstream(bad) << replace(shipped_text(), "  stale_state_periods:", "  stale_state_period:");
  EXPECT_NO_THROW(parse_can(YamlNode::load_file(good)));
  try {
    parse_can(YamlNode::load_file(bad));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.key(), "runtime.failsafe.stale_state_period");
    EXPECT_NE(std::string(e.what()).find("did you mean runtime.failsafe.stale_state_periods?"), std::string::npos)
        << e.what();
  }
  // Only the sections a program needs: the other sections may be absent.
  const std::string can_only = shipped_text().substr(shipped_text().find("\ncan:\n"));
  EXPECT_NO_THROW(parse_can(YamlNode::load_string(can_only.substr(0, can_only.find("\nekf:")), "can.yaml")));
}

// The schema and the parsers say the same thing: every key a parser asks for is declared, and
// every declared key is asked for by some parser (so none is accepted and then ignored).
std::set<std::string> asked_by_every_parser(const YamlNode& root) {
  const VehicleConfig v = parse_vehicle(root);
  parse_pd(root);
  parse_sim(root, v, true);
  for (const auto& n : scenario_names(root)) parse_scenario(root, n);
  parse_runtime(root);
  parse_can(root);
  parse_ekf(root);
  parse_nmpc(root, v.limits);
  parse_operator(root);
  parse_flight(root, WrenchBounds{});
  parse_dds(root);
  std::set<std::string> out;
  for (const auto& k : root.keys_asked()) {
    const std::string p = known_path_of(config_keys(), k);
    EXPECT_FALSE(p.empty()) << "a parser reads " << k << ", which config_keys() does not declare";
    out.insert(p);
  }
  return out;
}

std::string explicit_geometry_text() {
  std::string units = "  geometry:\n    type: explicit\n    units:\n";
  for (int i = 0; i < 6; ++i) {
    const double az = M_PI / 3 * i;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "      - {position_m: [%.6f, %.6f, 0], tilt_axis: [%.6f, %.6f, 0], thrust_dir0: [0, 0, 1],"
                  " rotors: 2, spin: [1, -1]}\n",
                  0.3 * std::cos(az), 0.3 * std::sin(az), std::cos(az), std::sin(az));
    units += buf;
  }
  std::string text = shipped_text();
  const auto a = text.find("  geometry:");
  const auto b = text.find("  rotor:");
  text = text.substr(0, a) + units + text.substr(b);
  // ... with the min-power allocation and every one of its keys (the shipped file has none).
  const std::string method = "    method: pseudo_inverse\n";
  const auto m = text.find(method);
  if (m == std::string::npos) return text;  // the key test then names the unread keys
  return text.substr(0, m) +
         "    method: min_power\n    min_power: {newton_iterations: 3, smoothing_N: 0.05, thrust_cap_fraction: 0.95,"
         " thrust_floor_fraction: 0.1, cap_penalty_1_N: 100, null_tilt_rate_fraction: 0.5}\n" +
         text.substr(m + method.size());
}

TEST(ConfigKeys, EveryDeclaredKeyIsReadByAParserAndEveryReadKeyIsDeclared) {
  std::set<std::string> asked = asked_by_every_parser(YamlNode::load_file(kShipped));
  for (const auto& p : asked_by_every_parser(YamlNode::load_string(explicit_geometry_text(), "explicit.yaml")))
    asked.insert(p);
  const auto declared_v = known_paths(config_keys());
  const std::set<std::string> declared(declared_v.begin(), declared_v.end());
  for (const auto& d : declared) EXPECT_EQ(asked.count(d), 1u) << d << " is declared but no parser reads it";
  for (const auto& a : asked) EXPECT_EQ(declared.count(a), 1u) << a;
  EXPECT_GT(declared.size(), 150u);  // the shipped config has ~170 keys
}

TEST(ConfigKeys, EditDistanceCountsOneEditPerTypo) {
  EXPECT_EQ(edit_distance("mass_kg", "mass_kg"), 0u);
  EXPECT_EQ(edit_distance("mass_kgg", "mass_kg"), 1u);    // insertion
  EXPECT_EQ(edit_distance("mas_kg", "mass_kg"), 1u);      // deletion
  EXPECT_EQ(edit_distance("mass_kq", "mass_kg"), 1u);     // substitution
  EXPECT_EQ(edit_distance("mass_gk", "mass_kg"), 1u);     // neighbours swapped
  EXPECT_EQ(edit_distance("MASS_KG", "mass_kg"), 0u);     // case-insensitive
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

}  // namespace
}  // namespace omav::config
