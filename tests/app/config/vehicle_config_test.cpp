#include "app/config/vehicle_config.hpp"

#include <gtest/gtest.h>

#include "tests/support/config_test_util.hpp"

#include <fstream>
#include <string>
#include <vector>

#include "app/config/pd_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"

namespace omav::config {
namespace {

const std::string kShipped = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string shipped_text() {
  std::ifstream f(kShipped);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string edit(const std::string& text, const std::string& pattern, const std::string& line) {
  return test::edit_line(text, pattern, line);
}

// Expects a ConfigError naming the file, the key and (a fragment of) what was expected.
void expect_error(const std::string& text, const std::string& key, const std::string& expected) {
  ASSERT_FALSE(expected.empty()) << "give the expected message text for " << key;
  const YamlNode root = YamlNode::load_string(text, "test.yaml");
  try {
    const VehicleConfig v = parse_vehicle(root);
    parse_pd(root);
    parse_sim(root, v, true);
    for (const auto& n : scenario_names(root)) parse_scenario(root, n);
    FAIL() << "no error for " << key;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_EQ(e.key(), key) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("test.yaml: " + key + ": expected ", 0), 0u) << msg;
  }
}

TEST(VehicleConfig, ShippedConfigParsesIntoThePapersVehicle) {
  const YamlNode root = YamlNode::load_file(kShipped);
  const VehicleConfig v = parse_vehicle(root);
  EXPECT_DOUBLE_EQ(v.body.mass_kg, 4.5);
  EXPECT_EQ(v.geometry.n_units, 6);
  EXPECT_EQ(v.geometry.n_rotors(), 12);
  EXPECT_NEAR((v.geometry.units[1].position_B_m - Vec3(0.15, 0.3 * std::sqrt(3.0) / 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.geometry.tilt_rate_limit_rad_s, 3.0);
  EXPECT_NO_THROW(parse_pd(root));
  const sim::PlantParams p = parse_sim(root, v, true);
  EXPECT_DOUBLE_EQ(p.mismatch.mass_scale, 1.05);
  EXPECT_DOUBLE_EQ(p.torque_disturbance_B_Nm.z(), 0.5);
  const sim::PlantParams off = parse_sim(root, v, false);
  EXPECT_DOUBLE_EQ(off.mismatch.mass_scale, 1.0);
  EXPECT_DOUBLE_EQ(off.torque_disturbance_B_Nm.norm(), 0.0);
  EXPECT_DOUBLE_EQ(off.noise.position_m, 0.002);  // noise stays with --disturbance off
  for (const char* s : {"figure8", "figure8-fast", "translation", "hover", "step"})
    EXPECT_NO_THROW(parse_scenario(root, s)) << s;
}

TEST(VehicleConfig, AllocationMethodAndItsParametersParse) {
  EXPECT_EQ(parse_vehicle(YamlNode::load_file(kShipped)).allocation.method, AllocationMethod::kPseudoInverse);
  const std::string text =
      edit(shipped_text(), "^    method: pseudo_inverse",
           "    method: min_power\n    min_power: {newton_iterations: 5, smoothing_N: 0.1, thrust_cap_fraction: 0.9,"
           " cap_penalty_1_N: 50, null_tilt_rate_fraction: 0.25}");
  const VehicleConfig v = parse_vehicle(YamlNode::load_string(text, "test.yaml"));
  EXPECT_EQ(v.allocation.method, AllocationMethod::kMinPower);
  EXPECT_EQ(v.allocation.min_power.newton_iterations, 5);
  EXPECT_DOUBLE_EQ(v.allocation.min_power.smoothing_N, 0.1);
  EXPECT_DOUBLE_EQ(v.allocation.min_power.thrust_cap_fraction, 0.9);
  EXPECT_DOUBLE_EQ(v.allocation.min_power.cap_penalty_1_N, 50.0);
  EXPECT_DOUBLE_EQ(v.allocation.min_power.null_tilt_rate_fraction, 0.25);
}

TEST(VehicleConfig, BadAllocationSettingsAreNamed) {
  expect_error(edit(shipped_text(), "^    method: pseudo_inverse", "    method: optimal"), "vehicle.allocation.method",
               "one of pseudo_inverse|min_power, got 'optimal'");
  expect_error(edit(shipped_text(), "^    method: pseudo_inverse",
                    "    method: min_power\n    min_power: {null_tilt_rate_fraction: 2}"),
               "vehicle.allocation.min_power.null_tilt_rate_fraction", "a number in [0.01, 1]");
  expect_error(edit(shipped_text(), "^    method: pseudo_inverse",
                    "    method: pseudo_inverse\n    min_power: {newton_iterations: 3}"),
               "vehicle.allocation.min_power", "no min_power block with method pseudo_inverse");
  // A fixed-rotor hexacopter has six columns and no null space to optimise over.
  std::string fixed = edit(shipped_text(), "^    rotors_per_unit:", "    rotors_per_unit: 1");
  fixed = edit(fixed, "^    spin:", "    spin: [1]\n    alternate_spin: true");
  fixed = edit(fixed, "^    tilt_locked:", "    tilt_locked: true");
  fixed = edit(fixed, "^    locked_angles_deg:", "    locked_angles_deg: [20, -20, 20, -20, 20, -20]");
  fixed = edit(fixed, "^    force_N:", "    force_N: [10.0, 10.0, 50.0]");
  fixed = edit(fixed, "^    method: pseudo_inverse", "    method: min_power");
  expect_error(fixed, "vehicle.allocation.method", "no null space");
}

TEST(VehicleConfig, MissingKeyIsNamed) {
  expect_error(edit(shipped_text(), "^  mass_kg:", ""), "vehicle.mass_kg", "a value (key is missing)");
}

TEST(VehicleConfig, WrongTypeIsNamed) {
  expect_error(edit(shipped_text(), "^  mass_kg:", "  mass_kg: heavy"), "vehicle.mass_kg", "a finite number");
}

TEST(VehicleConfig, NonPositiveMassIsRefused) {
  expect_error(edit(shipped_text(), "^  mass_kg:", "  mass_kg: -1"), "vehicle.mass_kg", "a positive number");
}

TEST(VehicleConfig, InertiaNotPositiveDefiniteIsRefused) {
  expect_error(edit(shipped_text(), "^  inertia_kg_m2:", "  inertia_kg_m2: [0.1, 0.0, 0.18]"),
               "vehicle.inertia_kg_m2", "positive-definite");
}

TEST(VehicleConfig, AsymmetricInertiaIsRefused) {
  expect_error(edit(shipped_text(), "^  inertia_kg_m2:",
                    "  inertia_kg_m2: [[0.1, 0.01, 0], [0, 0.1, 0], [0, 0, 0.18]]"),
               "vehicle.inertia_kg_m2", "symmetric");
}

TEST(VehicleConfig, RankDeficientGeometryIsRefused) {
  // Locked vertical rotors: no lateral force, rank(A) = 4.
  expect_error(edit(shipped_text(), "^    tilt_locked:", "    tilt_locked: true"), "vehicle.geometry", "rank 6");
}

TEST(VehicleConfig, MinAboveMaxIsRefused) {
  expect_error(edit(shipped_text(), "^    speed_min_rad_s:", "    speed_min_rad_s: 2000.0"),
               "vehicle.rotor.speed_min_rad_s", "<= speed_max_rad_s");
}

TEST(VehicleConfig, WrongListLengthIsNamed) {
  expect_error(edit(shipped_text(), "^    force_N:", "    force_N: [40.0, 40.0]"),
               "vehicle.wrench_limits.force_N", "a list of 3 numbers");
}

TEST(VehicleConfig, UnknownGeometryTypeIsNamed) {
  expect_error(edit(shipped_text(), "^    type: radial", "    type: octagon"), "vehicle.geometry.type",
               "one of radial|explicit");
}

TEST(VehicleConfig, BadSpinIsNamed) {
  expect_error(edit(shipped_text(), "^    spin:", "    spin: [1, 2]"), "vehicle.geometry.spin[1]", "+1 or -1");
}

TEST(VehicleConfig, NegativeNoiseIsRefused) {
  expect_error(edit(shipped_text(), "^    position_m: 0.002", "    position_m: -0.002"),
               "sim.noise.position_m", "a non-negative number");
}

TEST(VehicleConfig, NegativePdGainIsRefused) {
  expect_error(edit(shipped_text(), "^  kp_pos_1_s2:", "  kp_pos_1_s2: [16.0, -1.0, 16.0]"),
               "pd.kp_pos_1_s2[1]", "a number >= 0");
}

TEST(VehicleConfig, AScenariosOwnOverridesApplyWhenItIsFlownAndTheCommandLineWins) {
  YamlNode root = YamlNode::load_file(kShipped);
  // hover-90 and flip carry the wider force box (40 N < m g at 90°); figure8 carries nothing.
  EXPECT_TRUE(scenario_overrides(root, "figure8").empty());
  const std::vector<std::string> o = scenario_overrides(root, "hover-90");
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0], "vehicle.wrench_limits.force_N=[60.0,60.0,90.0]");
  EXPECT_DOUBLE_EQ(parse_vehicle(root).limits.f_max_B_N.x(), 40.0);
  for (const auto& a : o) root.set_override(a);
  root.set_override("vehicle.wrench_limits.force_N=[55.0,60.0,90.0]");  // --set after it wins
  const VehicleConfig v = parse_vehicle(root);
  EXPECT_DOUBLE_EQ(v.limits.f_max_B_N.x(), 55.0);
  EXPECT_DOUBLE_EQ(v.limits.f_max_B_N.y(), 60.0);
  EXPECT_TRUE(scenario_overrides(root, "no-such-scenario").empty());
}

TEST(VehicleConfig, BadScenarioOverridesAreNamed) {
  const std::string text = shipped_text();
  // The first `set:` line of the shipped file is flip's (a regex: the brackets escaped).
  const std::string kFlipSet = R"(^    set: \["vehicle\.wrench_limits)";
  // Not a list, no '=', a scenarios.* key, an unknown key: each an error naming the scenario's set.
  expect_error(edit(text, kFlipSet, "    set: 3"),
               "scenarios.flip.set", "a list of \"key.path=value\" overrides");
  expect_error(edit(text, kFlipSet, "    set: [\"vehicle.mass_kg\"]"),
               "scenarios.flip.set", "got 'vehicle.mass_kg'");
  expect_error(edit(text, kFlipSet,
                    "    set: [\"scenarios.flip.angle_deg=10\"]"),
               "scenarios.flip.set", "not of scenarios.*");
  YamlNode root = YamlNode::load_string(
      edit(text, kFlipSet, "    set: [\"vehicle.mass_kgg=4.0\"]"),
      "test.yaml");
  try {
    for (const auto& a : scenario_overrides(root, "flip")) root.set_override(a);
    FAIL() << "an unknown key in a scenario's set was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.mass_kgg") << e.what();
    EXPECT_NE(std::string(e.what()).find("mass_kg"), std::string::npos) << e.what();  // did you mean
  }
}

TEST(VehicleConfig, UnknownScenarioListsTheKnownOnes) {
  const YamlNode root = YamlNode::load_file(kShipped);
  try {
    parse_scenario(root, "loop");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "scenarios.loop");
    EXPECT_NE(std::string(e.what()).find("figure8"), std::string::npos);
  }
}

TEST(VehicleConfig, SyntaxErrorNamesTheFile) {
  const std::string path = std::string(OMAV_BINARY_DIR) + "/bad_syntax.yaml";
  std::ofstream(path) << "vehicle: [1, 2\n";
  try {
    YamlNode::load_file(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("valid YAML"), std::string::npos);
  }
}

TEST(VehicleConfig, MissingFileIsNamed) {
  try {
    YamlNode::load_file("/nonexistent/omav.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/omav.yaml");
  }
}

TEST(VehicleConfig, ExplicitFixedRotorGeometryIsExpressible) {
  // A fixed-rotor hexacopter with rotors canted ±30° about their arms, written out unit by unit.
  std::string units = "  geometry:\n    type: explicit\n    units:\n";
  for (int i = 0; i < 6; ++i) {
    const double az = M_PI / 3 * i;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "      - {position_m: [%.6f, %.6f, 0], tilt_axis: [%.6f, %.6f, 0], thrust_dir0: [0, 0, 1],"
                  " rotors: 1, spin: [%d], tilt_locked: true, locked_angle_deg: %d}\n",
                  0.3 * std::cos(az), 0.3 * std::sin(az), std::cos(az), std::sin(az), i % 2 ? -1 : 1,
                  i % 2 ? -30 : 30);
    units += buf;
  }
  std::string text = shipped_text();
  const auto a = text.find("  geometry:");
  const auto b = text.find("  rotor:");
  text = text.substr(0, a) + units + text.substr(b);
  text = edit(text, "^    speed_max_rad_s:", "    speed_max_rad_s: 1400.0");
  const VehicleConfig v = parse_vehicle(YamlNode::load_string(text, "fixed.yaml"));
  EXPECT_EQ(v.geometry.n_units, 6);
  EXPECT_TRUE(v.geometry.units[3].tilt_locked);
  EXPECT_NEAR(v.geometry.units[3].locked_angle_rad, -M_PI / 6, 1e-12);
}

// ---- plausibility ranges (issue 15 item 4; the ranges and their reasons: docs/config.md) ----

void expect_loads(const std::string& text) {
  const YamlNode root = YamlNode::load_string(text, "test.yaml");
  EXPECT_NO_THROW(parse_sim(root, parse_vehicle(root), true));
}

TEST(VehicleRanges, TenGramsIsNotAnOmavAndTheMessageStatesTheRange) {
  expect_error(edit(shipped_text(), "^  mass_kg:", "  mass_kg: 0.01"), "vehicle.mass_kg",
               "a number in [0.1, 100] kg (a flying OMAV's mass), got 0.01");
  expect_error(edit(shipped_text(), "^  mass_kg:", "  mass_kg: 4500"), "vehicle.mass_kg", "[0.1, 100] kg");
  expect_loads(edit(shipped_text(), "^  mass_kg:", "  mass_kg: 0.1"));  // the lower bound itself
}

TEST(VehicleRanges, InertiaMomentsInRangeAndOfARigidBody) {
  expect_error(edit(shipped_text(), "^  inertia_kg_m2:", "  inertia_kg_m2: [1.0e-6, 1.0e-6, 1.5e-6]"),
               "vehicle.inertia_kg_m2", "a number in [1e-05, 100] kg m^2 (each principal moment");
  expect_error(edit(shipped_text(), "^  inertia_kg_m2:", "  inertia_kg_m2: [100, 100, 180]"),
               "vehicle.inertia_kg_m2", "got 180");
  // J_zz > J_xx + J_yy is no rigid body (a flat plate has J_zz = J_xx + J_yy exactly).
  expect_error(edit(shipped_text(), "^  inertia_kg_m2:", "  inertia_kg_m2: [0.10, 0.10, 0.25]"),
               "vehicle.inertia_kg_m2", "largest <= sum of the other two), got 0.1, 0.1, 0.25");
  expect_loads(edit(shipped_text(), "^  inertia_kg_m2:", "  inertia_kg_m2: [0.10, 0.10, 0.20]"));
}

TEST(VehicleRanges, GravityIsEarthsSurfaceGravity) {
  expect_error(edit(shipped_text(), "^  gravity_m_s2:", "  gravity_m_s2: 1.0"), "vehicle.gravity_m_s2",
               "a number in [9.75, 9.85] m/s^2 (Earth's surface gravity), got 1");
  expect_loads(edit(shipped_text(), "^  gravity_m_s2:", "  gravity_m_s2: 9.78"));  // equator
}

TEST(VehicleRanges, ArmLengthInMillimetresIsRefused) {
  expect_error(edit(shipped_text(), "^    arm_length_m:", "    arm_length_m: 300"), "vehicle.geometry.arm_length_m",
               "a number in [0.03, 3] m (rotor distance from the CoM), got 300");
  expect_error(edit(shipped_text(), "^    first_arm_angle_deg:", "    first_arm_angle_deg: 400"),
               "vehicle.geometry.first_arm_angle_deg", "a number in [-360, 360], got 400");
}

TEST(VehicleRanges, RotorConstantsFromPropellerPhysics) {
  expect_error(edit(shipped_text(), "^    thrust_coeff_N_s2:", "    thrust_coeff_N_s2: 1.0e-10"),
               "vehicle.rotor.thrust_coeff_N_s2", "a number in [5e-09, 0.02] N s^2");
  // k_m / k_f = 0.3 m: a 3 m propeller.
  expect_error(edit(shipped_text(), "^    drag_coeff_Nm_s2:", "    drag_coeff_Nm_s2: 3.0e-6"),
               "vehicle.rotor.drag_coeff_Nm_s2", "a number in [0, 2e-06] N m s^2 (k_m/k_f = (C_Q/C_T) D <= 0.2 m), got 3e-06");
  // 100000 rpm typed as rad/s.
  expect_error(edit(shipped_text(), "^    speed_max_rad_s:", "    speed_max_rad_s: 100000"),
               "vehicle.rotor.speed_max_rad_s", "a number in [50, 10000] rad/s (a subsonic propeller tip), got 100000");
  expect_error(edit(shipped_text(), "^  tilt_rate_limit_rad_s:", "  tilt_rate_limit_rad_s: 300"),
               "vehicle.tilt_rate_limit_rad_s", "a number in [0.1, 50] rad/s (a tilt servo's slew rate), got 300");
}

TEST(VehicleRanges, WrenchLimitsWithinWhatTheRotorsCanGive) {
  // 12 rotors × 1e-5 N s² × (1000 rad/s)² = 120 N of thrust in all.
  expect_error(edit(shipped_text(), "^    force_N:", "    force_N: [40.0, 40.0, 121.0]"),
               "vehicle.wrench_limits.force_N[2]", "at most the rotors' total thrust n k_f w_max^2 = 120 N, got 121");
  expect_loads(edit(shipped_text(), "^    force_N:", "    force_N: [40.0, 40.0, 120.0]"));
  // 12 × (1e-5 × 0.3 m + 1.6e-7) × 1e6 = 37.92 N m.
  expect_error(edit(shipped_text(), "^    torque_Nm:", "    torque_Nm: [6.0, 38.0, 4.0]"),
               "vehicle.wrench_limits.torque_Nm[1]", "= 37.92 N m, got 38");
  expect_loads(edit(shipped_text(), "^    torque_Nm:", "    torque_Nm: [6.0, 37.9, 4.0]"));
}

TEST(VehicleRanges, ExplicitUnitsNearTheBody) {
  std::string text = shipped_text();
  const auto a = text.find("  geometry:");
  const auto b = text.find("  rotor:");
  text = text.substr(0, a) +
         "  geometry:\n    type: explicit\n    units:\n"
         "      - {position_m: [30, 0, 0], tilt_axis: [1, 0, 0], thrust_dir0: [0, 0, 1], rotors: 1, spin: [1]}\n" +
         text.substr(b);
  expect_error(text, "vehicle.geometry.units[0].position_m", "a position within 3 m of the CoM");
}

TEST(SimRanges, ActuatorTimeConstantsAndMismatchScales) {
  expect_error(edit(shipped_text(), "^  rotor_time_constant_s:", "  rotor_time_constant_s: 20"),
               "sim.rotor_time_constant_s", "a number in [0.001, 1], got 20");
  expect_error(edit(shipped_text(), "^    mass_scale:", "    mass_scale: 10"), "sim.disturbance.mass_scale",
               "a number in [0.5, 2], got 10");
}

}  // namespace
}  // namespace omav::config

namespace omav::config {
namespace {

void expect_error_in(const YamlNode& root) {
  try {
    parse_vehicle(root);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), kShipped + ": vehicle.mass_kg: expected a number in [0.1, 100] kg (a flying "
                                                "OMAV's mass), got 0.01");
  }
}

TEST(ConfigOverride, ReplacesAnExistingValue) {
  YamlNode root = YamlNode::load_file(kShipped);
  root.set_override("vehicle.mass_kg=5.25");
  root.set_override("vehicle.wrench_limits.force_N=[0.9, 0.9, 90]");
  const VehicleConfig v = parse_vehicle(root);
  EXPECT_DOUBLE_EQ(v.body.mass_kg, 5.25);
  EXPECT_DOUBLE_EQ(v.limits.f_max_B_N.x(), 0.9);
}

TEST(ConfigOverride, UnknownKeyIsAnError) {
  YamlNode root = YamlNode::load_file(kShipped);
  try {
    root.set_override("vehicle.mass_kgs=5");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.mass_kgs");
    EXPECT_NE(std::string(e.what()).find("an existing key"), std::string::npos);
  }
  EXPECT_THROW(root.set_override("no_equals_sign"), ConfigError);
}

TEST(ConfigOverride, OverriddenValueIsStillValidated) {
  YamlNode root = YamlNode::load_file(kShipped);
  root.set_override("vehicle.mass_kg=-3");
  EXPECT_THROW(parse_vehicle(root), ConfigError);
}

TEST(ConfigOverride, AnUnknownKeyInSetSuggestsTheClosestOne) {
  YamlNode root = YamlNode::load_file(kShipped);
  try {
    root.set_override("vehicle.mass_kgs=5");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), kShipped + ": vehicle.mass_kgs: unknown key in --set (did you mean "
                                                "vehicle.mass_kg?); expected an existing key");
  }
  try {
    root.set_override("vehicel.mass_kg=5");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicel");
    EXPECT_NE(std::string(e.what()).find("did you mean vehicle?"), std::string::npos) << e.what();
  }
  // A known key the file leaves out cannot be added (as before).
  try {
    root.set_override("vehicle.geometry.alternate_spin=true");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected an existing key (overrides cannot add keys)"), std::string::npos);
  }
}

TEST(ConfigOverride, TheValueIsCheckedLikeTheFile) {
  auto error_of = [](const std::string& assignment) {
    YamlNode root = YamlNode::load_file(kShipped);
    try {
      root.set_override(assignment);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of("vehicle.rotor={thrust_coeff_N_s2: 1e-5, drag_coeff_Nm_s2: 1.6e-7, speed_min_rad_s: 0,"
                     " speed_max_rad_s: 1000, speed_max: 900}"),
            kShipped + ": vehicle.rotor.speed_max: unknown key in --set vehicle.rotor (did you mean "
                       "vehicle.rotor.speed_max_rad_s?)");
  EXPECT_EQ(error_of("vehicle.wrench_limits={force_N: [1, 1, 90], force_N: [2, 2, 90], torque_Nm: [1, 1, 1]}"),
            kShipped + ": vehicle.wrench_limits.force_N: duplicate key (twice in --set vehicle.wrench_limits; give "
                       "each key once)");
  // A new geometry type makes the radial keys unknown: they are named with their line.
  const std::string e = error_of("vehicle.geometry.type=explicit");
  EXPECT_NE(e.find(": vehicle.geometry.arms: unknown key for type: explicit at line "), std::string::npos) << e;
  // The value's range is the parser's check, as for the file.
  YamlNode root = YamlNode::load_file(kShipped);
  root.set_override("vehicle.mass_kg=0.01");
  expect_error_in(root);
}

}  // namespace
}  // namespace omav::config
