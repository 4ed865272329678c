#include "app/config/can_config.hpp"

#include <gtest/gtest.h>

#include "tests/support/config_test_util.hpp"

#include <string>

namespace omav::config {
namespace {

const char* kGood = R"(
can:
  iface: can1
  node_id: 42
  priorities: {esc: 3, servo: 6, status: 25}
  sndbuf_bytes: 8192
  rx_fifo_priority: 85
  node_status_period_s: 0.5
  escs:
    slots: 4
    index: [3, 2, 1, 0]
    direction: [1, -1, 1, -1]
    speed_min_rad_s: 100.0
    speed_max_rad_s: 900.0
    raw_min: 500
    raw_max: 8000
  servos:
    actuator_id: [10, 11]
    sign: [1, -1]
    offset_rad: [0.1, -0.2]
  telemetry:
    required: false
    esc_timeout_s: 0.2
    servo_timeout_s: 0.3
    esc_error_limit: 5
    tilt_error_limit_rad: 0.15
    tilt_error_time_s: 0.4
    health_fault_fails_write: false
  state_input:
    source: 127.0.0.1:47801
    max_position_m: 200.0
    max_velocity_m_s: 20.0
    max_rate_rad_s: 10.0
    max_quat_norm_error: 0.01
    stamp_future_tolerance_s: 0.001
    stamp_max_age_s: 0.05
)";

using test::replace;

void expect_error(const std::string& yaml, const std::string& key, const std::string& what) {
  test::expect_config_error([](const YamlNode& n) { parse_can(n); }, yaml, key, what);
}

TEST(CanConfig, ParsesEveryField) {
  const auto c = parse_can(YamlNode::load_string(kGood, "test.yaml"));
  const auto& p = c.actuators;
  EXPECT_EQ(p.iface, "can1");
  EXPECT_EQ(p.node_id, 42);
  EXPECT_EQ(p.esc_priority, 3);
  EXPECT_EQ(p.servo_priority, 6);
  EXPECT_EQ(p.status_priority, 25);
  EXPECT_EQ(p.sndbuf_bytes, 8192);
  EXPECT_EQ(c.rx_fifo_priority, 85);
  EXPECT_DOUBLE_EQ(p.node_status_period_s, 0.5);
  EXPECT_EQ(p.n_esc_slots, 4);
  EXPECT_EQ(p.n_rotors, 4);
  EXPECT_EQ(p.esc_index[0], 3);
  EXPECT_EQ(p.esc_index[3], 0);
  EXPECT_EQ(p.direction[1], -1);
  EXPECT_DOUBLE_EQ(p.speed_min_rad_s, 100.0);
  EXPECT_DOUBLE_EQ(p.speed_max_rad_s, 900.0);
  EXPECT_EQ(p.raw_min, 500);
  EXPECT_EQ(p.raw_max, 8000);
  EXPECT_EQ(p.n_servos, 2);
  EXPECT_EQ(p.actuator_id[1], 11);
  EXPECT_EQ(p.servo_sign[1], -1);
  EXPECT_DOUBLE_EQ(p.servo_offset_rad[1], -0.2);
  EXPECT_FALSE(p.telemetry_required);
  EXPECT_DOUBLE_EQ(p.esc_timeout_s, 0.2);
  EXPECT_DOUBLE_EQ(p.servo_timeout_s, 0.3);
  EXPECT_EQ(p.esc_error_limit, 5u);
  EXPECT_DOUBLE_EQ(p.tilt_error_limit_rad, 0.15);
  EXPECT_DOUBLE_EQ(p.tilt_error_time_s, 0.4);
  EXPECT_FALSE(p.health_fault_fails_write);
  const auto& si = c.state_input;
  EXPECT_FALSE(si.source.any);
  EXPECT_EQ(si.source.addr_host, 0x7F000001u);
  EXPECT_EQ(si.source.port, 47801);
  EXPECT_DOUBLE_EQ(si.limits.max_position_m, 200.0);
  EXPECT_DOUBLE_EQ(si.limits.max_velocity_m_s, 20.0);
  EXPECT_DOUBLE_EQ(si.limits.max_rate_rad_s, 10.0);
  EXPECT_DOUBLE_EQ(si.limits.max_quat_norm_error, 0.01);
  EXPECT_EQ(si.stamp.future_tolerance_ns, 1'000'000);
  EXPECT_EQ(si.stamp.max_age_ns, 50'000'000);
}

TEST(CanConfig, ProjectConfigParses) {
  const auto c = parse_can(YamlNode::load_file(std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml"));
  EXPECT_EQ(c.actuators.n_rotors, 12);
  EXPECT_EQ(c.actuators.n_servos, 6);
  // The shipped state-input keys are the driver's defaults.
  const drivers::udp_state::UdpStateParams d;
  EXPECT_TRUE(c.state_input.source.any);
  EXPECT_EQ(c.state_input.limits.max_position_m, d.limits.max_position_m);
  EXPECT_EQ(c.state_input.limits.max_velocity_m_s, d.limits.max_velocity_m_s);
  EXPECT_EQ(c.state_input.limits.max_rate_rad_s, d.limits.max_rate_rad_s);
  EXPECT_EQ(c.state_input.limits.max_quat_norm_error, d.limits.max_quat_norm_error);
  EXPECT_EQ(c.state_input.stamp.future_tolerance_ns, d.stamp.future_tolerance_ns);
  EXPECT_EQ(c.state_input.stamp.max_age_ns, d.stamp.max_age_ns);
}

TEST(CanConfig, EveryErrorNamesItsKey) {
  expect_error("vehicle: {}\n", "can", "key is missing");
  EXPECT_THROW(YamlNode::load_string("x: 1", "test.yaml"), ConfigError);  // an unknown section
  expect_error(replace(kGood, "iface: can1", "iface: averyveryverylongname"), "can.iface", "1..15");
  expect_error(replace(kGood, "node_id: 42", "node_id: 0"), "can.node_id", "[1, 127]");
  expect_error(replace(kGood, "node_id: 42", "node_id: 128"), "can.node_id", "[1, 127]");
  expect_error(replace(kGood, "esc: 3", "esc: 32"), "can.priorities.esc", "[0, 31]");
  expect_error(replace(kGood, "servo: 6", "servo: -1"), "can.priorities.servo", "[0, 31]");
  expect_error(replace(kGood, "status: 25", "status: x"), "can.priorities.status", "an integer");
  expect_error(replace(kGood, "sndbuf_bytes: 8192", "sndbuf_bytes: 10"), "can.sndbuf_bytes", "[1024");
  expect_error(replace(kGood, "rx_fifo_priority: 85", "rx_fifo_priority: 100"), "can.rx_fifo_priority", "[0, 99]");
  expect_error(replace(kGood, "node_status_period_s: 0.5", "node_status_period_s: 2"), "can.node_status_period_s", "[0.002, 1]");
  expect_error(replace(kGood, "slots: 4", "slots: 21"), "can.escs.slots", "[1, 20]");
  expect_error(replace(kGood, "index: [3, 2, 1, 0]", "index: [3, 2, 1, 4]"), "can.escs.index[3]", "[0, 3]");
  expect_error(replace(kGood, "index: [3, 2, 1, 0]", "index: [3, 2, 1, 1]"), "can.escs.index", "distinct");
  expect_error(replace(kGood, "index: [3, 2, 1, 0]", "index: [3, 2, 1.5, 0]"), "can.escs.index[2]", "an integer");
  expect_error(replace(kGood, "index: [3, 2, 1, 0]", "index: 3"), "can.escs.index", "a mapping or a list");
  expect_error(replace(kGood, "direction: [1, -1, 1, -1]", "direction: [1, -1, 1]"), "can.escs.direction", "a list of 4");
  expect_error(replace(kGood, "direction: [1, -1, 1, -1]", "direction: [1, -1, 0, -1]"), "can.escs.direction[2]", "+1 or -1");
  expect_error(replace(kGood, "speed_min_rad_s: 100.0", "speed_min_rad_s: -1"), "can.escs.speed_min_rad_s", "non-negative");
  expect_error(replace(kGood, "speed_max_rad_s: 900.0", "speed_max_rad_s: 50"), "can.escs.speed_max_rad_s", "> speed_min");
  expect_error(replace(kGood, "raw_min: 500", "raw_min: -1"), "can.escs.raw_min", "[0, 8190]");
  expect_error(replace(kGood, "raw_max: 8000", "raw_max: 9000"), "can.escs.raw_max", "[1, 8191]");
  expect_error(replace(kGood, "raw_max: 8000", "raw_max: 400"), "can.escs.raw_max", "> raw_min");
  expect_error(replace(kGood, "actuator_id: [10, 11]", "actuator_id: [10, 256]"), "can.servos.actuator_id[1]", "[0, 255]");
  expect_error(replace(kGood, "actuator_id: [10, 11]", "actuator_id: [10, 10]"), "can.servos.actuator_id", "distinct");
  expect_error(replace(kGood, "sign: [1, -1]", "sign: [1, 2]"), "can.servos.sign[1]", "[-1, 1]");
  expect_error(replace(kGood, "offset_rad: [0.1, -0.2]", "offset_rad: [0.1]"), "can.servos.offset_rad", "a list of 2");
  expect_error(replace(kGood, "offset_rad: [0.1, -0.2]", "offset_rad: [0.1, 4.0]"), "can.servos.offset_rad[1]", "[-3.2, 3.2]");
  expect_error(replace(kGood, "required: false", "required: maybe"), "can.telemetry.required", "true or false");
  expect_error(replace(kGood, "esc_timeout_s: 0.2", "esc_timeout_s: 0"), "can.telemetry.esc_timeout_s", "positive");
  expect_error(replace(kGood, "servo_timeout_s: 0.3", "servo_timeout_s: -1"), "can.telemetry.servo_timeout_s", "positive");
  expect_error(replace(kGood, "esc_error_limit: 5", "esc_error_limit: -5"), "can.telemetry.esc_error_limit", "[0, 1000000]");
  expect_error(replace(kGood, "tilt_error_limit_rad: 0.15", "tilt_error_limit_rad: 0"), "can.telemetry.tilt_error_limit_rad", "positive");
  expect_error(replace(kGood, "tilt_error_time_s: 0.4", "tilt_error_time_s: -0.1"), "can.telemetry.tilt_error_time_s", "non-negative");
  expect_error(replace(kGood, "health_fault_fails_write: false", "health_fault_fails_write: 3"), "can.telemetry.health_fault_fails_write", "true or false");
  // The section left out (cut from the text: a renamed one is an unknown key, see ConfigKeys).
  expect_error(replace(kGood, R"(  state_input:
    source: 127.0.0.1:47801
    max_position_m: 200.0
    max_velocity_m_s: 20.0
    max_rate_rad_s: 10.0
    max_quat_norm_error: 0.01
    stamp_future_tolerance_s: 0.001
    stamp_max_age_s: 0.05
)", ""), "can.state_input", "key is missing");
  expect_error(replace(kGood, "source: 127.0.0.1:47801", "source: localhost"), "can.state_input.source", "expected any, A.B.C.D or A.B.C.D:PORT");
  expect_error(replace(kGood, "source: 127.0.0.1:47801", "source: 127.0.0.1:0"), "can.state_input.source", "port not in 1..65535");
  expect_error(replace(kGood, "max_position_m: 200.0", "max_position_m: 1e308"), "can.state_input.max_position_m", "[1, 1e+06]");
  expect_error(replace(kGood, "max_velocity_m_s: 20.0", "max_velocity_m_s: .nan"), "can.state_input.max_velocity_m_s", "finite");
  expect_error(replace(kGood, "max_rate_rad_s: 10.0", "max_rate_rad_s: 0"), "can.state_input.max_rate_rad_s", "[0.1, 1000]");
  expect_error(replace(kGood, "max_quat_norm_error: 0.01", "max_quat_norm_error: 0"), "can.state_input.max_quat_norm_error", "[1e-06, 0.5]");
  expect_error(replace(kGood, "stamp_future_tolerance_s: 0.001", "stamp_future_tolerance_s: -0.001"), "can.state_input.stamp_future_tolerance_s", "[0, 1]");
  expect_error(replace(kGood, "stamp_max_age_s: 0.05", "stamp_max_age_s: 3600"), "can.state_input.stamp_max_age_s", "[0.001, 10]");
}

}  // namespace
}  // namespace omav::config
