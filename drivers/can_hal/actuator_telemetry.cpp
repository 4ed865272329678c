#include "drivers/can_hal/actuator_telemetry.hpp"

#include <cmath>

#include "drivers/dronecan/messages.hpp"

namespace omav::drivers::can_hal {

namespace dc = omav::drivers::dronecan;
namespace {
constexpr auto kRelaxed = std::memory_order_relaxed;
std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(s * 1e9); }
}  // namespace

ActuatorTelemetry::ActuatorTelemetry(const CanActuatorParams& p) noexcept : p_(p) {}

int ActuatorTelemetry::servo_of_actuator(int actuator_id) const noexcept {
  for (int u = 0; u < p_.n_servos; ++u)
    if (p_.actuator_id[static_cast<std::size_t>(u)] == actuator_id) return u;
  return -1;
}

bool ActuatorTelemetry::esc_slot_used(int slot) const noexcept {
  for (int r = 0; r < p_.n_rotors; ++r)
    if (p_.esc_index[static_cast<std::size_t>(r)] == slot) return true;
  return false;
}

bool ActuatorTelemetry::on_transfer(const dc::RxTransfer& t, std::int64_t now_ns) noexcept {
  if (t.type == nullptr) return true;
  if (t.type->id == dc::kEscStatus.id) {
    dc::EscStatus m;
    if (!dc::decode(t.payload, t.length, m)) {
      malformed_.fetch_add(1, kRelaxed);
      return false;
    }
    if (m.esc_index >= kMaxEscSlots || !esc_slot_used(m.esc_index)) {
      unknown_index_.fetch_add(1, kRelaxed);
      return true;
    }
    Esc& e = esc_[m.esc_index];
    if (!e.seen.load(kRelaxed)) e.first_errors.store(m.error_count, kRelaxed);
    e.errors.store(m.error_count, kRelaxed);
    e.voltage.store(m.voltage_V, kRelaxed);
    e.current.store(m.current_A, kRelaxed);
    e.temperature.store(m.temperature_K, kRelaxed);
    e.rpm.store(m.rpm, kRelaxed);
    e.last_ns.store(now_ns, kRelaxed);
    e.seen.store(true, std::memory_order_release);
    return true;
  }
  if (t.type->id == dc::kActuatorStatus.id) {
    dc::ActuatorStatus m;
    if (!dc::decode(t.payload, t.length, m)) {
      malformed_.fetch_add(1, kRelaxed);
      return false;
    }
    const int u = servo_of_actuator(m.actuator_id);
    if (u < 0) {
      unknown_index_.fetch_add(1, kRelaxed);
      return true;
    }
    Servo& s = servo_[static_cast<std::size_t>(u)];
    const double pos = static_cast<double>(m.position);
    s.reported.store(pos, kRelaxed);
    s.last_ns.store(now_ns, kRelaxed);
    s.seen.store(true, std::memory_order_release);
    const double err = std::isfinite(pos) ? std::fabs(s.commanded.load(kRelaxed) - pos) : HUGE_VAL;
    if (err > p_.tilt_error_limit_rad) {
      if (s.off_track_since_ns.load(kRelaxed) < 0) s.off_track_since_ns.store(now_ns, kRelaxed);
    } else {
      s.off_track_since_ns.store(-1, kRelaxed);
    }
    return true;
  }
  return true;
}

void ActuatorTelemetry::note_commanded_tilt(int u, double position_rad) noexcept {
  if (u >= 0 && u < kMaxTiltUnits) servo_[static_cast<std::size_t>(u)].commanded.store(position_rad, kRelaxed);
}

ActuatorHealth ActuatorTelemetry::health(std::int64_t now_ns) const noexcept {
  ActuatorHealth h;
  for (int slot = 0; slot < kMaxEscSlots; ++slot) {
    if (!esc_slot_used(slot)) continue;
    const Esc& e = esc_[static_cast<std::size_t>(slot)];
    const bool seen = e.seen.load(std::memory_order_acquire);
    if (p_.telemetry_required && (!seen || now_ns - e.last_ns.load(kRelaxed) > to_ns(p_.esc_timeout_s))) {
      ++h.escs_silent;
      h.faults |= kEscSilent;
    }
    if (seen && e.errors.load(kRelaxed) - e.first_errors.load(kRelaxed) > p_.esc_error_limit) {
      ++h.escs_erroring;
      h.faults |= kEscErrors;
    }
  }
  for (int u = 0; u < p_.n_servos; ++u) {
    const Servo& s = servo_[static_cast<std::size_t>(u)];
    const bool seen = s.seen.load(std::memory_order_acquire);
    const bool fresh = seen && now_ns - s.last_ns.load(kRelaxed) <= to_ns(p_.servo_timeout_s);
    if (p_.telemetry_required && !fresh) {
      ++h.servos_silent;
      h.faults |= kServoSilent;
    }
    if (fresh) {
      const double err = std::fabs(s.commanded.load(kRelaxed) - s.reported.load(kRelaxed));
      if (err > h.max_tilt_error_rad || !std::isfinite(err)) h.max_tilt_error_rad = err;
      const std::int64_t since = s.off_track_since_ns.load(kRelaxed);
      if (since >= 0 && now_ns - since > to_ns(p_.tilt_error_time_s)) {
        ++h.servos_off_track;
        h.faults |= kTiltTracking;
      }
    }
  }
  h.ok = h.faults == 0;
  return h;
}

EscTelemetry ActuatorTelemetry::esc(int slot) const noexcept {
  EscTelemetry t;
  if (slot < 0 || slot >= kMaxEscSlots) return t;
  const Esc& e = esc_[static_cast<std::size_t>(slot)];
  t.seen = e.seen.load(std::memory_order_acquire);
  t.last_ns = e.last_ns.load(kRelaxed);
  t.error_count = e.errors.load(kRelaxed);
  t.voltage_V = e.voltage.load(kRelaxed);
  t.current_A = e.current.load(kRelaxed);
  t.temperature_K = e.temperature.load(kRelaxed);
  t.rpm = e.rpm.load(kRelaxed);
  return t;
}

double ActuatorTelemetry::reported_tilt_rad(int u) const noexcept {
  return u >= 0 && u < kMaxTiltUnits ? servo_[static_cast<std::size_t>(u)].reported.load(kRelaxed) : 0.0;
}
double ActuatorTelemetry::commanded_tilt_rad(int u) const noexcept {
  return u >= 0 && u < kMaxTiltUnits ? servo_[static_cast<std::size_t>(u)].commanded.load(kRelaxed) : 0.0;
}

}  // namespace omav::drivers::can_hal
