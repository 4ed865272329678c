#include "drivers/dronecan/messages.hpp"

#include "drivers/dronecan/bit_stream.hpp"
#include "drivers/dronecan/float16.hpp"

namespace omav::drivers::dronecan {

namespace {
template <typename T>
T clamp(T v, T lo, T hi) noexcept {
  return v < lo ? lo : (v > hi ? hi : v);
}
void put_f16(BitWriter& w, float v) noexcept { w.put_unsigned(float16_from_float(v), 16); }
float get_f16(BitReader& r) noexcept {
  return float16_to_float(static_cast<std::uint16_t>(r.get_unsigned(16)));
}
std::size_t finish(const BitWriter& w) noexcept { return w.overflow() ? 0 : w.byte_length(); }
}  // namespace

// ---- uavcan.equipment.esc.RawCommand (tail array of int14) ----
std::size_t encode(const RawCommand& m, std::uint8_t* buf, std::size_t cap) noexcept {
  if (m.n < 0 || m.n > kRawCommandMax) return 0;
  BitWriter w(buf, cap);
  for (int i = 0; i < m.n; ++i) {
    const std::int16_t v = clamp(m.cmd[static_cast<std::size_t>(i)], kRawCommandMin, kRawCommandMaxValue);
    w.put_signed(v, 14);
  }
  return finish(w);
}

bool decode(const std::uint8_t* p, std::size_t n, RawCommand& out) noexcept {
  // Tail array: as many whole 14-bit elements as the payload holds; the padding to the next
  // byte must be shorter than one element, i.e. the payload is exactly ceil(k*14/8) bytes.
  const std::size_t k = (n * 8) / 14;
  if (k > static_cast<std::size_t>(kRawCommandMax) || (k * 14 + 7) / 8 != n) return false;
  BitReader r(p, n);
  out.n = static_cast<int>(k);
  for (std::size_t i = 0; i < k; ++i) out.cmd[i] = static_cast<std::int16_t>(r.get_signed(14));
  return !r.underflow();
}

// ---- uavcan.equipment.actuator.ArrayCommand (tail array of 32-bit Command) ----
std::size_t encode(const ArrayCommand& m, std::uint8_t* buf, std::size_t cap) noexcept {
  if (m.n < 0 || m.n > kArrayCommandMax) return 0;
  BitWriter w(buf, cap);
  for (int i = 0; i < m.n; ++i) {
    const ActuatorCommand& c = m.commands[static_cast<std::size_t>(i)];
    w.put_unsigned(c.actuator_id, 8);
    w.put_unsigned(c.command_type, 8);
    put_f16(w, c.command_value);
  }
  return finish(w);
}

bool decode(const std::uint8_t* p, std::size_t n, ArrayCommand& out) noexcept {
  if (n % 4 != 0 || n / 4 > static_cast<std::size_t>(kArrayCommandMax)) return false;
  BitReader r(p, n);
  out.n = static_cast<int>(n / 4);
  for (std::size_t i = 0; i < n / 4; ++i) {
    ActuatorCommand& c = out.commands[i];
    c.actuator_id = static_cast<std::uint8_t>(r.get_unsigned(8));
    c.command_type = static_cast<std::uint8_t>(r.get_unsigned(8));
    c.command_value = get_f16(r);
  }
  return !r.underflow();
}

// ---- uavcan.protocol.NodeStatus ----
std::size_t encode(const NodeStatus& m, std::uint8_t* buf, std::size_t cap) noexcept {
  if (m.health > 3 || m.mode > 7 || m.sub_mode > 7) return 0;
  BitWriter w(buf, cap);
  w.put_unsigned(m.uptime_sec, 32);
  w.put_unsigned(m.health, 2);
  w.put_unsigned(m.mode, 3);
  w.put_unsigned(m.sub_mode, 3);
  w.put_unsigned(m.vendor_specific_status_code, 16);
  return finish(w);
}

bool decode(const std::uint8_t* p, std::size_t n, NodeStatus& out) noexcept {
  if (n != 7) return false;
  BitReader r(p, n);
  out.uptime_sec = static_cast<std::uint32_t>(r.get_unsigned(32));
  out.health = static_cast<std::uint8_t>(r.get_unsigned(2));
  out.mode = static_cast<std::uint8_t>(r.get_unsigned(3));
  out.sub_mode = static_cast<std::uint8_t>(r.get_unsigned(3));
  out.vendor_specific_status_code = static_cast<std::uint16_t>(r.get_unsigned(16));
  return !r.underflow();
}

// ---- uavcan.equipment.esc.Status ----
std::size_t encode(const EscStatus& m, std::uint8_t* buf, std::size_t cap) noexcept {
  BitWriter w(buf, cap);
  w.put_unsigned(m.error_count, 32);
  put_f16(w, m.voltage_V);
  put_f16(w, m.current_A);
  put_f16(w, m.temperature_K);
  w.put_signed(clamp<std::int32_t>(m.rpm, -131072, 131071), 18);
  w.put_unsigned(clamp<std::uint8_t>(m.power_rating_pct, 0, 127), 7);
  if (m.esc_index > 31) return 0;
  w.put_unsigned(m.esc_index, 5);
  return finish(w);
}

bool decode(const std::uint8_t* p, std::size_t n, EscStatus& out) noexcept {
  if (n != 14) return false;
  BitReader r(p, n);
  out.error_count = static_cast<std::uint32_t>(r.get_unsigned(32));
  out.voltage_V = get_f16(r);
  out.current_A = get_f16(r);
  out.temperature_K = get_f16(r);
  out.rpm = static_cast<std::int32_t>(r.get_signed(18));
  out.power_rating_pct = static_cast<std::uint8_t>(r.get_unsigned(7));
  out.esc_index = static_cast<std::uint8_t>(r.get_unsigned(5));
  return !r.underflow();
}

// ---- uavcan.equipment.actuator.Status ----
std::size_t encode(const ActuatorStatus& m, std::uint8_t* buf, std::size_t cap) noexcept {
  BitWriter w(buf, cap);
  w.put_unsigned(m.actuator_id, 8);
  put_f16(w, m.position);
  put_f16(w, m.force);
  put_f16(w, m.speed);
  w.skip(1);  // void1
  w.put_unsigned(clamp<std::uint8_t>(m.power_rating_pct, 0, 127), 7);
  return finish(w);
}

bool decode(const std::uint8_t* p, std::size_t n, ActuatorStatus& out) noexcept {
  if (n != 8) return false;
  BitReader r(p, n);
  out.actuator_id = static_cast<std::uint8_t>(r.get_unsigned(8));
  out.position = get_f16(r);
  out.force = get_f16(r);
  out.speed = get_f16(r);
  r.skip(1);
  out.power_rating_pct = static_cast<std::uint8_t>(r.get_unsigned(7));
  return !r.underflow();
}

}  // namespace omav::drivers::dronecan
