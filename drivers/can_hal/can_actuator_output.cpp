#include "drivers/can_hal/can_actuator_output.hpp"

#include <cmath>

#include "drivers/can_hal/rotor_raw_map.hpp"
#include "drivers/dronecan/messages.hpp"

namespace omav::drivers::can_hal {

namespace dc = omav::drivers::dronecan;
namespace {
constexpr auto kRelaxed = std::memory_order_relaxed;
}

CanActuatorOutput::CanActuatorOutput(const CanActuatorParams& p, FrameSink& sink, const hal::Clock& clock,
                                     ActuatorTelemetry* telemetry) noexcept
    : p_(p), sink_(sink), clock_(clock), telemetry_(telemetry) {
  // Parameters come validated from app/config/can_config; out-of-range sizes or slots would
  // index past fixed arrays, so such a configuration makes every write() kNotReady.
  params_ok_ = p_.n_rotors >= 0 && p_.n_rotors <= kMaxRotors && p_.n_servos >= 0 &&
               p_.n_servos <= kMaxTiltUnits && p_.n_esc_slots >= 0 && p_.n_esc_slots <= dc::kRawCommandMax &&
               p_.speed_max_rad_s > p_.speed_min_rad_s && p_.raw_max > p_.raw_min;
  for (int r = 0; params_ok_ && r < p_.n_rotors; ++r) {
    const int slot = p_.esc_index[static_cast<std::size_t>(r)];
    params_ok_ = slot >= 0 && slot < p_.n_esc_slots;
  }
}

int CanActuatorOutput::raw_for_speed(double w) const noexcept { return can_hal::raw_for_speed(p_, w); }

double CanActuatorOutput::speed_for_raw(int raw) const noexcept { return can_hal::speed_for_raw(p_, raw); }

bool CanActuatorOutput::add_transfer(const dc::DataType& t, std::uint8_t prio, dc::TransferIdCounter& tid,
                                     const std::uint8_t* payload, std::size_t n, std::int64_t stamp_ns) noexcept {
  const std::size_t room = tick_.size() - tick_n_;
  const std::size_t k = room < dc::kMaxFramesPerTransfer
                            ? 0
                            : dc::make_frames({&t, prio, p_.node_id, tid.next()}, payload, n, stamp_ns,
                                              tick_.data() + tick_n_, dc::kMaxFramesPerTransfer);
  if (k == 0) {
    counters_.transfers_dropped.fetch_add(1, kRelaxed);
    return false;
  }
  tick_n_ += k;
  xfer_end_[n_xfers_++] = tick_n_;
  return true;
}

bool CanActuatorOutput::add_node_status(std::int64_t now_ns, bool healthy) noexcept {
  if (now_ns < next_status_ns_) return false;
  next_status_ns_ = now_ns + static_cast<std::int64_t>(p_.node_status_period_s * 1e9);
  dc::NodeStatus s;
  s.uptime_sec = static_cast<std::uint32_t>((now_ns - start_ns_) / 1'000'000'000);
  s.health = static_cast<std::uint8_t>(healthy ? dc::NodeHealth::kOk : dc::NodeHealth::kWarning);
  s.mode = static_cast<std::uint8_t>(dc::NodeMode::kOperational);
  std::uint8_t buf[dc::kMaxPayloadBytes];
  const std::size_t n = dc::encode(s, buf, sizeof buf);
  return add_transfer(dc::kNodeStatus, p_.status_priority, tid_status_, buf, n, now_ns);
}

hal::OutputStatus CanActuatorOutput::write(const hal::ActuatorCommand& cmd) noexcept {
  counters_.writes.fetch_add(1, kRelaxed);
  if (!params_ok_) return hal::OutputStatus::kNotReady;
  const int n_rotors = p_.n_rotors < kMaxRotors ? p_.n_rotors : kMaxRotors;
  const int n_servos = p_.n_servos < kMaxTiltUnits ? p_.n_servos : kMaxTiltUnits;
  std::int64_t now = cmd_clock_ != nullptr ? cmd_clock_->now_ns(cmd) : -1;
  if (now < 0) now = clock_.now_ns();
  if (start_ns_ < 0) {
    start_ns_ = now;
    next_status_ns_ = now;
  }
  // Validate the whole command first: nothing is sent from a bad one.
  bool valid = cmd.n_rotors == p_.n_rotors && cmd.n_units == p_.n_servos;
  for (int r = 0; valid && r < p_.n_rotors; ++r) valid = std::isfinite(cmd.rotor_speed_rad_s[static_cast<std::size_t>(r)]);
  for (int u = 0; valid && u < p_.n_servos; ++u) valid = std::isfinite(cmd.tilt_rad[static_cast<std::size_t>(u)]);
  if (!valid) {
    counters_.invalid_commands.fetch_add(1, kRelaxed);
    return hal::OutputStatus::kDropped;
  }

  dc::RawCommand raw;
  raw.n = p_.n_esc_slots;
  for (int r = 0; r < n_rotors; ++r) {
    const auto i = static_cast<std::size_t>(r);
    const int v = cmd.armed ? p_.direction[i] * raw_for_speed(cmd.rotor_speed_rad_s[i]) : 0;
    raw.cmd[static_cast<std::size_t>(p_.esc_index[i]) % raw.cmd.size()] = static_cast<std::int16_t>(v);
  }
  dc::ArrayCommand arr;
  arr.n = n_servos;
  for (int u = 0; u < n_servos; ++u) {
    const auto i = static_cast<std::size_t>(u);
    if (cmd.armed) last_tilt_rad_[i] = p_.servo_sign[i] * cmd.tilt_rad[i] + p_.servo_offset_rad[i];
    arr.commands[i] = {static_cast<std::uint8_t>(p_.actuator_id[i]),
                       static_cast<std::uint8_t>(dc::ActuatorCommandType::kPosition),
                       static_cast<float>(last_tilt_rad_[i])};
    if (telemetry_ != nullptr) telemetry_->note_commanded_tilt(u, last_tilt_rad_[i]);
  }

  // One batch: RawCommand, ArrayCommand, NodeStatus (when due). Health first: the
  // heartbeat reports it.
  const bool healthy = telemetry_ == nullptr || telemetry_->health(now).ok;
  tick_n_ = 0;
  n_xfers_ = 0;
  std::uint8_t buf[dc::kMaxPayloadBytes];
  std::size_t n = dc::encode(raw, buf, sizeof buf);
  bool built = add_transfer(dc::kEscRawCommand, p_.esc_priority, tid_esc_, buf, n, now);
  n = dc::encode(arr, buf, sizeof buf);
  built = add_transfer(dc::kActuatorArrayCommand, p_.servo_priority, tid_servo_, buf, n, now) && built;
  const std::size_t status_at = n_xfers_;
  const bool status_due = add_node_status(now, healthy);

  TxResult refusal = TxResult::kSent;
  const std::size_t sent = tick_n_ == 0 ? 0 : sink_.send_batch(tick_.data(), tick_n_, &refusal);
  counters_.frames_sent.fetch_add(sent, kRelaxed);
  for (std::size_t x = 0; x < n_xfers_; ++x) {
    if (xfer_end_[x] <= sent) {
      counters_.transfers_sent.fetch_add(1, kRelaxed);
      if (status_due && x == status_at) counters_.node_status_sent.fetch_add(1, kRelaxed);
    } else {
      counters_.transfers_dropped.fetch_add(1, kRelaxed);  // refused frame's transfer, and later ones
    }
  }

  if (!built || (refusal != TxResult::kSent && refusal != TxResult::kQueueFull)) return hal::OutputStatus::kBusError;
  if (!healthy) {
    counters_.health_faulty_writes.fetch_add(1, kRelaxed);
    if (p_.health_fault_fails_write) return hal::OutputStatus::kBusError;
  }
  if (refusal == TxResult::kQueueFull) return hal::OutputStatus::kDropped;
  return hal::OutputStatus::kOk;
}

}  // namespace omav::drivers::can_hal
