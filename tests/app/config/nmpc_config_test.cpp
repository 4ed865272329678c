#include "app/config/nmpc_config.hpp"

#include <gtest/gtest.h>

#include "tests/support/config_test_util.hpp"

#include <fstream>
#include <sstream>

namespace omav::config {
namespace {

const std::string kShipped = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string shipped_text() {
  std::ifstream f(kShipped);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

WrenchLimits vehicle_limits() {
  WrenchLimits l;
  l.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  l.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  return l;
}

std::string edit(const std::string& text, const std::string& pattern, const std::string& line) {
  return test::edit_line(text, pattern, line);
}

void expect_error(const std::string& text, const std::string& key, const std::string& expected) {
  test::expect_config_error([](const YamlNode& n) { parse_nmpc(n, vehicle_limits()); }, text, key, expected);
}

TEST(NmpcConfig, ShippedSectionIsThePapersSetup) {
  const nmpc::NmpcParams p = parse_nmpc(YamlNode::load_file(kShipped), vehicle_limits());
  EXPECT_EQ(p.horizon_steps, 20);  // paper IV-A: N = 20, Δt = 0.05 s
  EXPECT_DOUBLE_EQ(p.dt_s, 0.05);
  EXPECT_EQ(p.sqp_iterations, 1);
  EXPECT_EQ(p.apply, nmpc::ApplyMode::kInterpolate);
  // Issue 14: the QP's warm-start rule and feedback deadline as shipped.
  EXPECT_DOUBLE_EQ(p.qp_warm_start_slack_min, 1.0);
  EXPECT_DOUBLE_EQ(p.qp_warm_start_near_min, 1e-3);
  EXPECT_DOUBLE_EQ(p.qp_feedback_budget_us, 200.0);  // the shipped 0.2 ms (issue 14)
  EXPECT_TRUE(p.terminal_care);
  // Force/torque bounds default to the vehicle's wrench limits, symmetric.
  EXPECT_EQ(p.f_max_B_N, Vec3(40.0, 40.0, 90.0));
  EXPECT_EQ(p.f_min_B_N, Vec3(-40.0, -40.0, -90.0));
  EXPECT_EQ(p.tau_max_B_Nm, Vec3(6.0, 6.0, 4.0));
  EXPECT_GT(p.r_force_rate.minCoeff(), 0.0);
}

TEST(NmpcConfig, LateralForceBoundOfFig10IsAConfigChange) {
  std::string t = shipped_text();
  t = edit(t, "^    force_max_B_N:", "    force_max_B_N: [0.9, 0.9, 90.0]");
  t = edit(t, "^    force_min_B_N:", "    force_min_B_N: [-0.9, -0.9, 0.0]");
  t = edit(t, "^  apply:", "  apply: zoh");
  t = edit(t, "^  horizon_steps:", "  horizon_steps: 10");
  const nmpc::NmpcParams p = parse_nmpc(YamlNode::load_string(t, "t.yaml"), vehicle_limits());
  EXPECT_EQ(p.f_max_B_N, Vec3(0.9, 0.9, 90.0));
  EXPECT_EQ(p.f_min_B_N, Vec3(-0.9, -0.9, 0.0));
  EXPECT_EQ(p.apply, nmpc::ApplyMode::kZeroOrderHold);
  EXPECT_EQ(p.horizon_steps, 10);
}

TEST(NmpcConfig, WrenchConstraintsDefaultToTheBoxAndSwitchToTheEnvelope) {
  const nmpc::NmpcParams shipped = parse_nmpc(YamlNode::load_file(kShipped), vehicle_limits());
  EXPECT_EQ(shipped.wrench_constraints, nmpc::WrenchConstraints::kBox);
  EXPECT_DOUBLE_EQ(shipped.envelope.options.thrust_margin, 0.03);
  EXPECT_DOUBLE_EQ(shipped.envelope.options.tilt_rate_margin, 0.1);
  std::string t = shipped_text();
  t = edit(t, "^  wrench_constraints:", "  wrench_constraints: envelope");
  t = edit(t, "^    thrust_margin_fraction:", "    thrust_margin_fraction: 0.05");
  t = edit(t, "^    tilt_row_min_thrust_fraction:", "    tilt_row_min_thrust_fraction: 0.2");
  const nmpc::NmpcParams p = parse_nmpc(YamlNode::load_string(t, "t.yaml"), vehicle_limits());
  EXPECT_EQ(p.wrench_constraints, nmpc::WrenchConstraints::kEnvelope);
  EXPECT_DOUBLE_EQ(p.envelope.options.thrust_margin, 0.05);
  EXPECT_DOUBLE_EQ(p.envelope.options.tilt_row_min_thrust, 0.2);
}

TEST(NmpcConfig, EveryBadValueNamesFileKeyAndExpectation) {
  const std::string t = shipped_text();
  expect_error(edit(t, "^  horizon_steps:", "  horizon_steps: 15"), "nmpc.horizon_steps",
               "one of the compiled horizons 10, 20");
  expect_error(edit(t, "^  horizon_steps:", "  horizon_steps: 2.5"), "nmpc.horizon_steps",
               "an integer");
  expect_error(edit(t, "^  dt_s:", "  dt_s: 0"), "nmpc.dt_s", "a number in [0.001, 1]");
  expect_error(edit(t, "^  dt_s:", "  dt_s: fast"), "nmpc.dt_s", "number");
  expect_error(edit(t, "^  integrator_substeps:", "  integrator_substeps: 0"),
               "nmpc.integrator_substeps", "an integer in [1, 20]");
  expect_error(edit(t, "^    q_position:", "    q_position: [1.0, 2.0]"),
               "nmpc.weights.q_position", "a list of 3 numbers");
  expect_error(edit(t, "^    q_attitude:", "    q_attitude: [1.0, -2.0, 3.0]"),
               "nmpc.weights.q_attitude[1]", "a number >= 0");
  expect_error(edit(t, "^    q_rate:", "    q_rate: [1.0, .nan, 3.0]"), "nmpc.weights.q_rate[1]",
               "a finite number");
  expect_error(edit(t, "^    r_force_rate:", "    r_force_rate: [0.0, 1.0, 1.0]"),
               "nmpc.weights.r_force_rate", "3 numbers > 0");
  expect_error(edit(t, "^    r_torque_rate:", ""), "nmpc.weights.r_torque_rate", "key is missing");
  EXPECT_THROW(YamlNode::load_string(edit(t, "^    r_torque_rate:", "    r_torque_rate_typo: [1, 1, 1]"), "t.yaml"),
               ConfigError);  // misspelt: an unknown key at load (config_keys_test)
  expect_error(edit(t, "^    force_rate_max_B_N_s:", "    force_rate_max_B_N_s: [1, 0, 1]"),
               "nmpc.bounds.force_rate_max_B_N_s", "3 numbers > 0");
  expect_error(edit(t, "^    torque_rate_max_B_Nm_s:", "    torque_rate_max_B_Nm_s: 5"),
               "nmpc.bounds.torque_rate_max_B_Nm_s", "a list of 3 numbers");
  expect_error(edit(edit(t, "^    force_max_B_N:", "    force_max_B_N: [1, 1, 1]"),
                    "^    force_min_B_N:", "    force_min_B_N: [0, 2, 0]"),
               "nmpc.bounds.force_min_B_N", "each component below force_max_B_N");
  expect_error(edit(t, "^    force_max_B_N:", "    force_max_B_N: vehicles"),
               "nmpc.bounds.force_max_B_N", "a list of 3 numbers");
  expect_error(edit(t, "^    torque_max_B_Nm:", "    torque_max_B_Nm: [1, -1, 1]"),
               "nmpc.bounds.torque_max_B_Nm[1]", "a number >= 0");
  expect_error(edit(t, "^  actuator_lead_s:", "  actuator_lead_s: 0.5"), "nmpc.actuator_lead_s",
               "a number in [0, 0.05]");
  expect_error(edit(t, "^  qp_warm_start_min:", "  qp_warm_start_min: 0"),
               "nmpc.qp_warm_start_min", "a number in [1e-12, 1]");
  expect_error(edit(t, "^  qp_warm_start_slack_min:", "  qp_warm_start_slack_min: -1"),
               "nmpc.qp_warm_start_slack_min", "a number in [1e-12, 1000]");
  expect_error(edit(t, "^  qp_warm_start_near_min:", "  qp_warm_start_near_min: 2"),
               "nmpc.qp_warm_start_near_min", "a number in [1e-12, 1]");
  expect_error(edit(t, "^  qp_feedback_budget_us:", "  qp_feedback_budget_us: -5"),
               "nmpc.qp_feedback_budget_us", "a number in [0, 1e+06]");
  expect_error(edit(t, "^  terminal_care:", "  terminal_care: maybe"), "nmpc.terminal_care",
               "true or false");
  expect_error(edit(t, "^  sqp_iterations:", "  sqp_iterations: 0"), "nmpc.sqp_iterations",
               "an integer in [1, 10]");
  expect_error(edit(t, "^  apply:", "  apply: foh"), "nmpc.apply", "one of interpolate|zoh");
  expect_error(edit(t, "^  qp_max_iterations:", "  qp_max_iterations: 0"),
               "nmpc.qp_max_iterations", "an integer in [1, 200]");
  expect_error(edit(t, "^  qp_tolerance:", "  qp_tolerance: 1.0"), "nmpc.qp_tolerance", "a number in [1e-12, 0.01]");
  expect_error(edit(t, "^  wrench_constraints:", "  wrench_constraints: polytope"),
               "nmpc.wrench_constraints", "one of box|envelope");
  expect_error(edit(t, "^    thrust_margin_fraction:", "    thrust_margin_fraction: 0.7"),
               "nmpc.envelope.thrust_margin_fraction", "a number in [0, 0.5]");
  expect_error(edit(t, "^    tilt_rate_margin_fraction:", "    tilt_rate_margin_fraction: -0.1"),
               "nmpc.envelope.tilt_rate_margin_fraction", "a number in [0, 0.9]");
  EXPECT_THROW(YamlNode::load_string(edit(t, "^    thrust_margin_fraction:", "    thrust_margin: 0.1"), "t.yaml"),
               ConfigError);  // the schema knows the envelope's keys
  ASSERT_FALSE(std::regex_search(t.substr(t.find("\nnmpc:") + 6), std::regex("\n[a-z]")));  // no section after nmpc:
  expect_error(t.substr(0, t.find("\nnmpc:") + 1), "nmpc", "key is missing");  // nmpc: is the last section
}

}  // namespace
}  // namespace omav::config
