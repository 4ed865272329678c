#include "app/config/ekf_config.hpp"

#include <gtest/gtest.h>

#include "tests/support/config_test_util.hpp"

#include <string>

namespace omav::config {
namespace {

const char* kGood = R"(
ekf:
  disturbance_time_constant_s: 0.3
  nominal_measurement_rate_hz: 250
  gate_probability: 0.999
  gate_recovery_samples: 7
  max_measurement_age_s: 0.04
  process_noise:
    accel_m_s2_rt_s: 0.07
    ang_accel_rad_s2_rt_s: 0.0
  measurement_noise:
    position_m: 0.003
    attitude_deg: 0.5
    velocity_m_s: 0.025
    rate_rad_s: 0.015
  initial_std:
    position_m: 0.02
    velocity_m_s: 0.06
    attitude_deg: 2.0
    rate_rad_s: 0.03
    force_N: 4.0
    torque_Nm: 0.6
  observer: rigid_body
  actuator_lag:
    time_constant_s: 0.03
    disturbance_time_constant_s: 0.12
)";

using test::replace;

void expect_error(const std::string& yaml, const std::string& key, const std::string& what) {
  test::expect_config_error([](const YamlNode& n) { parse_ekf(n); }, yaml, key, what);
}

TEST(EkfConfig, ParsesEveryFieldAndConvertsDegrees) {
  const DisturbanceEkfParams p = parse_ekf(YamlNode::load_string(kGood, "test.yaml"));
  const double d2r = 3.14159265358979323846 / 180.0;
  EXPECT_DOUBLE_EQ(p.disturbance_time_constant_s, 0.3);
  EXPECT_DOUBLE_EQ(p.nominal_measurement_rate_hz, 250.0);
  EXPECT_DOUBLE_EQ(p.gate_probability, 0.999);
  EXPECT_EQ(p.gate_recovery_samples, 7);
  EXPECT_DOUBLE_EQ(p.max_measurement_age_s, 0.04);
  EXPECT_DOUBLE_EQ(p.accel_noise_m_s2_rt_s, 0.07);
  EXPECT_DOUBLE_EQ(p.ang_accel_noise_rad_s2_rt_s, 0.0);
  EXPECT_DOUBLE_EQ(p.position_std_m, 0.003);
  EXPECT_NEAR(p.attitude_std_rad, 0.5 * d2r, 1e-15);
  EXPECT_DOUBLE_EQ(p.velocity_std_m_s, 0.025);
  EXPECT_DOUBLE_EQ(p.rate_std_rad_s, 0.015);
  EXPECT_DOUBLE_EQ(p.init_position_std_m, 0.02);
  EXPECT_DOUBLE_EQ(p.init_velocity_std_m_s, 0.06);
  EXPECT_NEAR(p.init_attitude_std_rad, 2.0 * d2r, 1e-15);
  EXPECT_DOUBLE_EQ(p.init_rate_std_rad_s, 0.03);
  EXPECT_DOUBLE_EQ(p.init_force_std_N, 4.0);
  EXPECT_DOUBLE_EQ(p.init_torque_std_Nm, 0.6);
}

TEST(EkfConfig, ObserverSwitchSelectsTheActuatorLagModelAndItsOwnKnob) {
  const DisturbanceEkfParams rb = parse_ekf(YamlNode::load_string(kGood, "test.yaml"));
  EXPECT_EQ(rb.actuator_time_constant_s, 0.0);  // the paper's filter: no actuator model
  EXPECT_DOUBLE_EQ(rb.disturbance_time_constant_s, 0.3);
  const DisturbanceEkfParams lag = parse_ekf(
      YamlNode::load_string(replace(kGood, "observer: rigid_body", "observer: actuator_lag"), "test.yaml"));
  EXPECT_DOUBLE_EQ(lag.actuator_time_constant_s, 0.03);
  EXPECT_DOUBLE_EQ(lag.disturbance_time_constant_s, 0.12);
  expect_error(replace(kGood, "observer: rigid_body", "observer: fast"), "ekf.observer", "rigid_body");
  // The unselected block is still validated (a typo does not wait for the switch).
  expect_error(replace(kGood, "time_constant_s: 0.03", "time_constant_s: 3"), "ekf.actuator_lag.time_constant_s",
               "in [0.001, 1]");
}

TEST(EkfConfig, ShippedConfigParsesAndMatchesTheSimulatedSensorNoise) {
  const YamlNode root = YamlNode::load_file(std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml");
  const DisturbanceEkfParams p = parse_ekf(root);
  const YamlNode n = root.child("sim").child("noise");
  EXPECT_DOUBLE_EQ(p.position_std_m, n.number("position_m"));
  EXPECT_NEAR(p.attitude_std_rad, n.number("attitude_deg") * 3.14159265358979323846 / 180.0,
              1e-15);
  EXPECT_DOUBLE_EQ(p.velocity_std_m_s, n.number("velocity_m_s"));
  EXPECT_DOUBLE_EQ(p.rate_std_rad_s, n.number("rate_rad_s"));
  EXPECT_DOUBLE_EQ(p.nominal_measurement_rate_hz, root.child("sim").number("state_rate_hz"));
  // The actuator-lag observer models the simulated rotor lag.
  EXPECT_DOUBLE_EQ(root.child("ekf").child("actuator_lag").number("time_constant_s"),
                   root.child("sim").number("rotor_time_constant_s"));
}

TEST(EkfConfig, MissingSectionOrSubsection) {
  expect_error("vehicle: {}\n", "ekf", "key is missing");
  expect_error(replace(kGood, "  process_noise:\n    accel_m_s2_rt_s: 0.07\n    ang_accel_rad_s2_rt_s: 0.0\n", ""),
               "ekf.process_noise", "key is missing");
  expect_error(replace(kGood, "  measurement_noise:\n    position_m: 0.003\n    attitude_deg: 0.5\n"
                              "    velocity_m_s: 0.025\n    rate_rad_s: 0.015\n", ""),
               "ekf.measurement_noise", "key is missing");
  expect_error(replace(kGood, "  initial_std:\n    position_m: 0.02\n    velocity_m_s: 0.06\n    attitude_deg: 2.0\n"
                              "    rate_rad_s: 0.03\n    force_N: 4.0\n    torque_Nm: 0.6\n", ""),
               "ekf.initial_std", "key is missing");
  // A misspelt subsection is no longer "missing": it is refused at load as an unknown key.
  try {
    YamlNode::load_string(replace(kGood, "  process_noise:\n", "  process_noise_typo:\n"), "test.yaml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "test.yaml: ekf.process_noise_typo: unknown key at line 8 (did you mean ekf.process_noise?)");
  }
}

TEST(EkfConfig, ResponseKnobMustBeAPlausibleTimeConstant) {
  expect_error(replace(kGood, "disturbance_time_constant_s: 0.3", "disturbance_time_constant_s: 0"),
               "ekf.disturbance_time_constant_s", "in [0.01, 100]");
  expect_error(replace(kGood, "disturbance_time_constant_s: 0.3", "disturbance_time_constant_s: fast"),
               "ekf.disturbance_time_constant_s", "a finite number");
  expect_error(replace(kGood, "  disturbance_time_constant_s: 0.3\n", ""),
               "ekf.disturbance_time_constant_s", "key is missing");
}

TEST(EkfConfig, RatesGateAndAgeAreRangeChecked) {
  expect_error(replace(kGood, "nominal_measurement_rate_hz: 250", "nominal_measurement_rate_hz: 0.5"),
               "ekf.nominal_measurement_rate_hz", "in [1, 10000]");
  expect_error(replace(kGood, "gate_probability: 0.999", "gate_probability: 1.0"),
               "ekf.gate_probability", "in [0.9,");
  expect_error(replace(kGood, "gate_probability: 0.999", "gate_probability: 0.5"),
               "ekf.gate_probability", "in [0.9,");
  expect_error(replace(kGood, "gate_recovery_samples: 7", "gate_recovery_samples: 0"),
               "ekf.gate_recovery_samples", "an integer in [1, 1000]");
  expect_error(replace(kGood, "gate_recovery_samples: 7", "gate_recovery_samples: 2.5"),
               "ekf.gate_recovery_samples", "an integer");
  expect_error(replace(kGood, "max_measurement_age_s: 0.04", "max_measurement_age_s: 0"),
               "ekf.max_measurement_age_s", "a positive number");
}

TEST(EkfConfig, ProcessNoiseMayBeZeroButNotNegative) {
  expect_error(replace(kGood, "accel_m_s2_rt_s: 0.07", "accel_m_s2_rt_s: -0.1"),
               "ekf.process_noise.accel_m_s2_rt_s", "a non-negative number");
  expect_error(replace(kGood, "ang_accel_rad_s2_rt_s: 0.0", "ang_accel_rad_s2_rt_s: .nan"),
               "ekf.process_noise.ang_accel_rad_s2_rt_s", "a finite number");
}

TEST(EkfConfig, MeasurementNoiseMustBePositive) {
  expect_error(replace(kGood, "position_m: 0.003", "position_m: 0"),
               "ekf.measurement_noise.position_m", "a positive number");
  expect_error(replace(kGood, "attitude_deg: 0.5", "attitude_deg: 0"),
               "ekf.measurement_noise.attitude_deg", "in [1e-06, 90]");
  expect_error(replace(kGood, "velocity_m_s: 0.025", "velocity_m_s: -1"),
               "ekf.measurement_noise.velocity_m_s", "a positive number");
  expect_error(replace(kGood, "rate_rad_s: 0.015", "rate_rad_s: [1]"),
               "ekf.measurement_noise.rate_rad_s", "a finite number");
}

TEST(EkfConfig, InitialStdMustBePositive) {
  expect_error(replace(kGood, "position_m: 0.02", "position_m: 0"), "ekf.initial_std.position_m",
               "a positive number");
  expect_error(replace(kGood, "velocity_m_s: 0.06", "velocity_m_s: 0"),
               "ekf.initial_std.velocity_m_s", "a positive number");
  expect_error(replace(kGood, "attitude_deg: 2.0", "attitude_deg: 200"),
               "ekf.initial_std.attitude_deg", "in [1e-06, 180]");
  expect_error(replace(kGood, "rate_rad_s: 0.03", "rate_rad_s: 0"), "ekf.initial_std.rate_rad_s",
               "a positive number");
  expect_error(replace(kGood, "force_N: 4.0", "force_N: -4"), "ekf.initial_std.force_N",
               "a positive number");
  expect_error(replace(kGood, "torque_Nm: 0.6", "  "), "ekf.initial_std.torque_Nm",
               "key is missing");
}

}  // namespace
}  // namespace omav::config
