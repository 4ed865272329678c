#include "drivers/udp_state/state_packet.hpp"

#include <cmath>
#include <cstring>

namespace omav::drivers::udp_state {

namespace {
void put_u(std::uint8_t* p, std::uint64_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get_u(const std::uint8_t* p, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void put_f(std::uint8_t* p, double d) noexcept {
  std::uint64_t u;
  std::memcpy(&u, &d, 8);
  put_u(p, u, 8);
}
double get_f(const std::uint8_t* p) noexcept {
  const std::uint64_t u = get_u(p, 8);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}
}  // namespace

void encode_state(const hal::StateMeasurement& m, std::uint8_t (&out)[kStatePacketBytes]) noexcept {
  std::memset(out, 0, kStatePacketBytes);
  out[0] = 'O';
  out[1] = 'M';
  out[2] = 'S';
  out[3] = 'T';
  put_u(out + 4, kStatePacketVersion, 2);
  put_u(out + 8, m.seq, 4);
  put_u(out + 12, m.valid ? 1u : 0u, 4);
  put_u(out + 16, static_cast<std::uint64_t>(m.stamp_ns), 8);
  for (int i = 0; i < 3; ++i) {
    put_f(out + 24 + 8 * i, m.x.p_W_m[i]);
    put_f(out + 48 + 8 * i, m.x.v_B_m_s[i]);
    put_f(out + 104 + 8 * i, m.x.w_B_rad_s[i]);
  }
  put_f(out + 72, m.x.q_WB.w());
  put_f(out + 80, m.x.q_WB.x());
  put_f(out + 88, m.x.q_WB.y());
  put_f(out + 96, m.x.q_WB.z());
}

bool decode_state_fields(const std::uint8_t* p, std::size_t n, hal::StateMeasurement& out) noexcept {
  if (n != kStatePacketBytes || p[0] != 'O' || p[1] != 'M' || p[2] != 'S' || p[3] != 'T' ||
      get_u(p + 4, 2) != kStatePacketVersion)
    return false;
  hal::StateMeasurement m;
  m.seq = static_cast<std::uint32_t>(get_u(p + 8, 4));
  m.valid = (get_u(p + 12, 4) & 1u) != 0;
  m.stamp_ns = static_cast<std::int64_t>(get_u(p + 16, 8));
  for (int i = 0; i < 3; ++i) {
    m.x.p_W_m[i] = get_f(p + 24 + 8 * i);
    m.x.v_B_m_s[i] = get_f(p + 48 + 8 * i);
    m.x.w_B_rad_s[i] = get_f(p + 104 + 8 * i);
  }
  m.x.q_WB = Quat(get_f(p + 72), get_f(p + 80), get_f(p + 88), get_f(p + 96));
  out = m;
  return true;
}

bool decode_state(const std::uint8_t* p, std::size_t n, hal::StateMeasurement& out) noexcept {
  hal::StateMeasurement m;
  if (!decode_state_fields(p, n, m)) return false;
  const bool finite = m.x.p_W_m.allFinite() && m.x.v_B_m_s.allFinite() && m.x.w_B_rad_s.allFinite() &&
                      m.x.q_WB.coeffs().allFinite();
  if (!finite) return false;
  out = m;
  return true;
}

}  // namespace omav::drivers::udp_state
