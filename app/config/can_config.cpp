#include "app/config/can_config.hpp"

#include <cmath>
#include <set>

namespace omav::config {

namespace {

// A list of integers in [lo, hi] of length 1..max_n (or exactly n if n > 0).
std::vector<int> int_list(const YamlNode& n, const std::string& key, int lo, int hi, std::size_t max_n,
                          std::size_t exact = 0) {
  const YamlNode list = n.child(key);
  if (!list.is_sequence()) n.fail(key, "a list of integers");
  const std::size_t len = list.size();
  if (exact > 0 && len != exact)
    n.fail(key, "a list of " + std::to_string(exact) + " integers, got " + std::to_string(len));
  if (len == 0 || len > max_n) n.fail(key, "a list of 1.." + std::to_string(max_n) + " integers");
  const auto v = n.numbers(key, len, -1e18);
  std::vector<int> out;
  for (std::size_t i = 0; i < len; ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (v[i] != std::floor(v[i])) n.fail(k, "an integer");
    if (v[i] < lo || v[i] > hi)
      n.fail(k, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out.push_back(static_cast<int>(v[i]));
  }
  return out;
}

void unique(const YamlNode& n, const std::string& key, const std::vector<int>& v) {
  std::set<int> s(v.begin(), v.end());
  if (s.size() != v.size()) n.fail(key, "distinct values");
}

void signs(const YamlNode& n, const std::string& key, const std::vector<int>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] != 1 && v[i] != -1) n.fail(key + "[" + std::to_string(i) + "]", "+1 or -1");
}

}  // namespace

CanConfig parse_can(const YamlNode& root) {
  const YamlNode c = root.child("can");
  CanConfig out;
  auto& p = out.actuators;
  p.iface = c.string("iface");
  if (p.iface.empty() || p.iface.size() > 15) c.fail("iface", "an interface name of 1..15 characters");
  p.node_id = static_cast<std::uint8_t>(c.integer("node_id", 1, 127));
  const YamlNode pr = c.child("priorities");
  p.esc_priority = static_cast<std::uint8_t>(pr.integer("esc", 0, 31));
  p.servo_priority = static_cast<std::uint8_t>(pr.integer("servo", 0, 31));
  p.status_priority = static_cast<std::uint8_t>(pr.integer("status", 0, 31));
  p.sndbuf_bytes = c.integer("sndbuf_bytes", 1024, 1 << 20);
  out.rx_fifo_priority = c.integer("rx_fifo_priority", 0, 99);
  p.node_status_period_s = c.in_range("node_status_period_s", 0.002, 1.0);  // NodeStatus rules

  const YamlNode e = c.child("escs");
  p.n_esc_slots = e.integer("slots", 1, 20);
  const auto idx = int_list(e, "index", 0, p.n_esc_slots - 1, static_cast<std::size_t>(kMaxRotors));
  unique(e, "index", idx);
  const auto dir = int_list(e, "direction", -1, 1, static_cast<std::size_t>(kMaxRotors), idx.size());
  signs(e, "direction", dir);
  p.n_rotors = static_cast<int>(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    p.esc_index[i] = idx[i];
    p.direction[i] = dir[i];
  }
  p.speed_min_rad_s = e.non_negative("speed_min_rad_s");
  p.speed_max_rad_s = e.positive("speed_max_rad_s");
  if (p.speed_max_rad_s <= p.speed_min_rad_s) e.fail("speed_max_rad_s", "a number > speed_min_rad_s");
  p.raw_min = e.integer("raw_min", 0, 8190);
  p.raw_max = e.integer("raw_max", 1, 8191);
  if (p.raw_max <= p.raw_min) e.fail("raw_max", "an integer > raw_min");

  const YamlNode s = c.child("servos");
  const auto ids = int_list(s, "actuator_id", 0, 255, static_cast<std::size_t>(kMaxTiltUnits));
  unique(s, "actuator_id", ids);
  const auto sg = int_list(s, "sign", -1, 1, static_cast<std::size_t>(kMaxTiltUnits), ids.size());
  signs(s, "sign", sg);
  const YamlNode offs = s.child("offset_rad");
  if (offs.size() != ids.size()) s.fail("offset_rad", "a list of " + std::to_string(ids.size()) + " numbers");
  const auto off = s.numbers("offset_rad", ids.size(), -3.2);
  p.n_servos = static_cast<int>(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (off[i] > 3.2) s.fail("offset_rad[" + std::to_string(i) + "]", "a number in [-3.2, 3.2]");
    p.actuator_id[i] = ids[i];
    p.servo_sign[i] = sg[i];
    p.servo_offset_rad[i] = off[i];
  }

  const YamlNode t = c.child("telemetry");
  p.telemetry_required = t.boolean("required");
  p.esc_timeout_s = t.positive("esc_timeout_s");
  p.servo_timeout_s = t.positive("servo_timeout_s");
  p.esc_error_limit = static_cast<std::uint32_t>(t.integer("esc_error_limit", 0, 1000000));
  p.tilt_error_limit_rad = t.positive("tilt_error_limit_rad");
  p.tilt_error_time_s = t.non_negative("tilt_error_time_s");
  p.health_fault_fails_write = t.boolean("health_fault_fails_write");

  const YamlNode si = c.child("state_input");
  auto& sp = out.state_input;
  std::string err;
  if (!drivers::udp_state::parse_source(si.string("source"), sp.source, &err)) si.fail("source", err);
  sp.limits.max_position_m = si.in_range("max_position_m", 1.0, 1e6);
  sp.limits.max_velocity_m_s = si.in_range("max_velocity_m_s", 0.1, 1e3);
  sp.limits.max_rate_rad_s = si.in_range("max_rate_rad_s", 0.1, 1e3);
  sp.limits.max_quat_norm_error = si.in_range("max_quat_norm_error", 1e-6, 0.5);
  sp.stamp.future_tolerance_ns = hal::s_to_ns(si.in_range("stamp_future_tolerance_s", 0.0, 1.0));
  sp.stamp.max_age_ns = hal::s_to_ns(si.in_range("stamp_max_age_s", 0.001, 10.0));
  return out;
}

KeyField can_keys() {
  using namespace keys;
  return key("can",
             mapping({value("iface"), value("node_id"),
                      key("priorities", mapping({value("esc"), value("servo"), value("status")})),
                      value("sndbuf_bytes"), value("rx_fifo_priority"), value("node_status_period_s"),
                      key("escs", mapping({value("slots"), value("index"), value("direction"),
                                           value("speed_min_rad_s"), value("speed_max_rad_s"),
                                           value("raw_min"), value("raw_max")})),
                      key("servos", mapping({value("actuator_id"), value("sign"), value("offset_rad")})),
                      key("telemetry", mapping({value("required"), value("esc_timeout_s"),
                                                value("servo_timeout_s"), value("esc_error_limit"),
                                                value("tilt_error_limit_rad"), value("tilt_error_time_s"),
                                                value("health_fault_fails_write")})),
                      key("state_input", mapping({value("source"), value("max_position_m"),
                                                  value("max_velocity_m_s"), value("max_rate_rad_s"),
                                                  value("max_quat_norm_error"), value("stamp_future_tolerance_s"),
                                                  value("stamp_max_age_s")}))}));
}

}  // namespace omav::config
