#include "app/omav_fc/can_bridge.hpp"

#include <net/if.h>

#include <cstdio>

#include "app/runtime/periodic_loop.hpp"

namespace omav::fc {

bool RuntimeStateInput::read_latest(hal::StateMeasurement& out) noexcept {
  if (tb_ == nullptr || !tb_->valid()) return false;
  if (!in_.read_latest(out)) return false;
  out.stamp_ns = tb_->runtime_from_monotonic(out.stamp_ns);  // sender's CLOCK_MONOTONIC → runtime time
  return true;
}

std::int64_t CommandMonotonicClock::now_ns(const hal::ActuatorCommand& cmd) const noexcept {
  if (tb_ == nullptr || !tb_->valid() || cmd.stamp_ns <= 0) return -1;
  return tb_->monotonic_from_runtime(cmd.stamp_ns);
}

bool CanBridge::open(config::CanConfig cfg, const std::string& iface, std::uint16_t state_port,
                     std::string* error, std::string* warning) {
  if (!iface.empty()) cfg.actuators.iface = iface;
  iface_ = cfg.actuators.iface;
  if (if_nametoindex(iface_.c_str()) == 0) {
    *error = "--hal can: CAN interface '" + iface_ +
             "' does not exist (create it, e.g. `ip link add dev " + iface_ +
             " type vcan && ip link set up " + iface_ + "`, or run under tools/vcan-run)";
    return false;
  }
  std::string e;
  if (!can_.open(cfg.actuators, cfg.rx_fifo_priority, clock_, &e, warning)) {
    *error = "--hal can: CAN interface '" + iface_ + "': " + e;
    return false;
  }
  if (!can_.socket().link_up()) {
    *error = "--hal can: CAN interface '" + iface_ + "' is down (ip link set up " + iface_ + ")";
    can_.close();
    return false;
  }
  can_.output().set_command_clock(&cmd_clock_);
  if (!udp_.open(state_port, cfg.state_input, &e)) {
    *error = "--hal can: state input UDP port " + std::to_string(state_port) + ": " + e;
    can_.close();
    return false;
  }
  return true;
}

hal::ActuatorOutput& CanBridge::actuator_output() noexcept { return can_.output(); }

void CanBridge::close() {
  can_.close();
  udp_.close();
}

nlohmann::json CanBridge::summary(std::int64_t now_mono_ns) {
  const auto& sc = can_.socket().counters();
  const auto rx = can_.rx();
  const auto h = can_.health(now_mono_ns);
  const auto& oc = can_.output().counters();
  const auto& uc = udp_.counters();
  return nlohmann::json{
      {"iface", iface_},
      {"link_up", can_.socket().link_up()},
      {"tx_frames", sc.tx_frames.load()},
      {"tx_dropped_full", sc.tx_dropped_full.load()},
      {"tx_dropped_down", sc.tx_dropped_down.load()},
      {"tx_errors", sc.tx_errors.load()},
      {"rx_frames", sc.rx_frames.load()},
      {"rx_kernel_drops", sc.rx_kernel_drops.load()},
      {"error_frames", sc.error_frames.load()},
      {"link_down_events", sc.link_down_events.load()},
      {"reopens", sc.reopens.load()},
      {"writes", oc.writes.load()},
      {"transfers_sent", oc.transfers_sent.load()},
      {"transfers_dropped", oc.transfers_dropped.load()},
      {"health_faulty_writes", oc.health_faulty_writes.load()},
      {"invalid_commands", oc.invalid_commands.load()},
      {"rx_transfers", rx.transfers},
      {"rx_crc_errors", rx.crc_errors},
      {"rx_toggle_errors", rx.toggle_errors},
      {"rx_malformed", rx.malformed},
      {"rx_timeouts", rx.timeouts},
      {"rx_reassembler_frames", rx.frames},
      {"rx_missed_start", rx.missed_start},
      {"rx_interrupted", rx.interrupted},
      {"rx_duplicates", rx.duplicates},
      {"rx_tid_gaps", rx.tid_gaps},
      {"rx_telemetry_malformed", rx.telemetry_malformed},
      {"rx_non_extended", sc.rx_non_extended.load()},
      {"health_ok", h.ok},
      {"health_faults", h.faults},
      {"escs_silent", h.escs_silent},
      {"servos_silent", h.servos_silent},
      {"escs_erroring", h.escs_erroring},
      {"servos_off_track", h.servos_off_track},
      {"rx_no_session", rx.no_session},
      {"state_received", udp_.received()},
      {"state_accepted", uc.accepted.load()},
      {"state_malformed", udp_.malformed()},
      {"state_out_of_order", udp_.out_of_order()},
      {"state_resyncs", uc.resyncs.load()},
      {"state_wrong_source", uc.wrong_source.load()},
      {"state_implausible_position", uc.implausible_position.load()},
      {"state_implausible_velocity", uc.implausible_velocity.load()},
      {"state_implausible_rate", uc.implausible_rate.load()},
      {"state_implausible_quaternion", uc.implausible_quaternion.load()},
      {"state_stamp_future", uc.stamp_future.load()},
      {"state_stamp_too_old", uc.stamp_too_old.load()}};
}

std::string CanBridge::status_line(std::int64_t now_mono_ns) const {
  const auto& sc = can_.socket().counters();
  const auto h = can_.health(now_mono_ns);
  char buf[320];
  const auto& uc = udp_.counters();
  const std::uint64_t refused = uc.malformed.load() + uc.out_of_order.load() + uc.wrong_source.load() +
                                uc.implausible_position.load() + uc.implausible_velocity.load() +
                                uc.implausible_rate.load() + uc.implausible_quaternion.load() +
                                uc.stamp_future.load() + uc.stamp_too_old.load();
  std::snprintf(buf, sizeof buf,
                "[can %s] link %s tx %llu drop %llu/%llu health %s (esc silent %d) no_session %llu state rx %llu "
                "refused %llu",
                iface_.c_str(), can_.socket().link_up() ? "up" : "DOWN",
                static_cast<unsigned long long>(sc.tx_frames.load()),
                static_cast<unsigned long long>(sc.tx_dropped_full.load()),
                static_cast<unsigned long long>(sc.tx_dropped_down.load()), h.ok ? "ok" : "FAULT", h.escs_silent,
                static_cast<unsigned long long>(can_.rx().no_session), static_cast<unsigned long long>(udp_.received()),
                static_cast<unsigned long long>(refused));
  return buf;
}

}  // namespace omav::fc
