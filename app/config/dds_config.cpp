#include "app/config/dds_config.hpp"

#include <cmath>

namespace omav::config {

namespace {

// A ROS 2 frame id as omav compares it: 1..31 printable bytes without spaces (the output
// messages keep frame ids in 32-byte fields, drivers/dds/output_messages.hpp).
std::string frame_id(const YamlNode& n, const char* key) {
  const std::string s = n.string(key);
  bool ok = !s.empty() && s.size() <= 31;
  for (char ch : s) ok = ok && ch > ' ' && ch < 127;
  if (!ok) n.fail(key, "a frame id of 1..31 printable bytes without spaces (e.g. world, base_link), got '" + s + "'");
  return s;
}

// ROS 2's name rules for one namespace (rcl's validate_namespace, drivers/dds/ros2_names):
// tokens of [A-Za-z0-9_] separated by '/', none empty or starting with a digit, no "__".
// Checked here too so a bad value is refused with the config's file and key.
std::string ros_namespace(const YamlNode& n, const char* key) {
  const std::string s = n.string(key);
  bool ok = !s.empty() && s.size() <= 64 && s.front() != '/' && s.back() != '/';
  bool token_start = true;
  for (std::size_t i = 0; ok && i < s.size(); ++i) {
    const char ch = s[i];
    const bool alnum = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_';
    if (ch == '/') {
      ok = !token_start;
      token_start = true;
      continue;
    }
    ok = alnum && !(token_start && ch >= '0' && ch <= '9') && !(ch == '_' && i > 0 && s[i - 1] == '_');
    token_start = false;
  }
  if (!ok)
    n.fail(key, "a ROS 2 namespace without leading or trailing '/': tokens of [A-Za-z0-9_], not starting with a "
                "digit, no '__', at most 64 bytes (e.g. omav), got '" + s + "'");
  return s;
}

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

DdsConfig parse_dds(const YamlNode& root) {
  const YamlNode d = root.child("dds");
  DdsConfig out;
  out.enabled = d.boolean("enabled");
  // 232: the highest domain whose DDSI ports (7400 + 250 d + ...) fit in 16 bits (ROS 2's limit too).
  out.domain_id = static_cast<std::uint32_t>(d.integer("domain_id", 0, 232));
  out.ns = ros_namespace(d, "namespace");
  out.world_frame_id = frame_id(d, "world_frame_id");
  out.body_frame_id = frame_id(d, "body_frame_id");
  if (out.world_frame_id == out.body_frame_id)
    d.fail("body_frame_id", "a frame other than world_frame_id ('" + out.world_frame_id + "'), got '" +
                                out.body_frame_id + "'");
  out.sender_clock_estimate = d.boolean("sender_clock_estimate");
  // Odometry stamps: the failsafe's stale time is 30 ms, so an age limit below it would refuse
  // samples the failsafe still flies on; above 1 s a sample is useless for control.
  out.odometry_max_age_ns = seconds_to_ns(d.in_range("odometry_max_age_s", 0.005, 1.0));
  out.odometry_future_tolerance_ns = seconds_to_ns(d.in_range("odometry_future_tolerance_s", 0.0, 0.1));
  out.poll_rate_hz = d.in_range("poll_rate_hz", 100.0, 5000.0);
  // Below the real-time threads (runtime.threads: 79..81), above everything SCHED_OTHER.
  out.fifo_priority = d.integer("fifo_priority", 0, 78);
  // The loopback receive path runs on the sender's CPU with preemption off: keep it off the
  // CPU of the 200 Hz allocation / 1 kHz sim threads (docs/runtime-measurements.md).
  out.cpu = d.integer("cpu", -1, 1023);
  out.odometry_handover = d.one_of("odometry_handover", {"io_thread", "listener"}) == "listener"
                              ? DdsConfig::OdometryHandover::kListener
                              : DdsConfig::OdometryHandover::kIoThread;
  const YamlNode r = d.child("rates_hz");
  // (0, 200]: the allocation rate is the newest data there is; > 0 keeps every output alive.
  out.rates.status = r.in_range("status", 0.1, 200.0);
  out.rates.predicted_path = r.in_range("predicted_path", 0.1, 200.0);
  out.rates.reference = r.in_range("reference", 0.1, 200.0);
  out.rates.wrench = r.in_range("wrench", 0.1, 200.0);
  out.rates.disturbance = r.in_range("disturbance", 0.1, 200.0);
  out.rates.actuators = r.in_range("actuators", 0.1, 200.0);
  return out;
}

KeyField dds_keys() {
  using namespace keys;
  return key("dds", mapping({value("enabled"), value("domain_id"), value("namespace"), value("world_frame_id"),
                             value("body_frame_id"), value("sender_clock_estimate"), value("odometry_max_age_s"),
                             value("odometry_future_tolerance_s"), value("poll_rate_hz"), value("fifo_priority"), value("cpu"),
                             value("odometry_handover"),
                             key("rates_hz", mapping({value("status"), value("predicted_path"), value("reference"),
                                                      value("wrench"), value("disturbance"),
                                                      value("actuators")}))}));
}

}  // namespace omav::config
