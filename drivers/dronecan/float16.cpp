#include "drivers/dronecan/float16.hpp"

#include <cstring>

namespace omav::drivers::dronecan {

namespace {
std::uint32_t bits_of(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
float float_of(std::uint32_t u) noexcept {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
}  // namespace

std::uint16_t float16_from_float_raw(float f) noexcept {
  const std::uint32_t u = bits_of(f);
  const auto sign = static_cast<std::uint16_t>((u >> 16) & 0x8000u);
  const std::uint32_t exp = (u >> 23) & 0xFFu;
  const std::uint32_t man = u & 0x7FFFFFu;
  if (exp == 0xFFu) return static_cast<std::uint16_t>(sign | (man != 0 ? 0x7FFFu : 0x7C00u));
  const int e = static_cast<int>(exp) - 127 + 15;  // re-biased exponent
  if (e >= 31) return static_cast<std::uint16_t>(sign | 0x7C00u);
  if (e <= 0) {
    // Subnormal result: the 24-bit significand shifted right by 14 − e (14..24); the last
    // bit shifted out is the half-ULP bit: set -> round the magnitude up (ties away).
    if (e < -10) return sign;  // below half the smallest subnormal (2^-25): ±0
    const std::uint32_t m = man | 0x800000u;
    const auto shift = static_cast<unsigned>(14 - e);
    const std::uint32_t half = (m >> shift) + ((m >> (shift - 1)) & 1u);  // 0x400: smallest normal
    return static_cast<std::uint16_t>(sign | half);
  }
  // Normal: keep 10 mantissa bits; bit 12 is the half-ULP bit. A carry may run into the
  // exponent (correct: the next binade), up to 0x7C00 = inf.
  const std::uint32_t half = ((static_cast<std::uint32_t>(e) << 10) | (man >> 13)) + ((man >> 12) & 1u);
  return static_cast<std::uint16_t>(sign | (half >= 0x7C00u ? 0x7C00u : half));
}

std::uint16_t float16_from_float(float f) noexcept {
  const std::uint16_t h = float16_from_float_raw(f);
  const bool finite = ((bits_of(f) >> 23) & 0xFFu) != 0xFFu;
  if (finite && (h & 0x7FFFu) == 0x7C00u) return static_cast<std::uint16_t>((h & 0x8000u) | 0x7BFFu);
  return h;
}

float float16_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1Fu;
  std::uint32_t man = h & 0x3FFu;
  if (exp == 0x1Fu) return float_of(sign | 0x7F800000u | (man << 13));
  if (exp == 0) {
    if (man == 0) return float_of(sign);
    int e = -14;  // subnormal: normalise
    while ((man & 0x400u) == 0) {
      man <<= 1;
      --e;
    }
    man &= 0x3FFu;
    return float_of(sign | (static_cast<std::uint32_t>(e + 127) << 23) | (man << 13));
  }
  return float_of(sign | ((exp - 15 + 127) << 23) | (man << 13));
}

}  // namespace omav::drivers::dronecan
