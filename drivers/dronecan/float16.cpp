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

std::uint16_t float16_from_float(float f) noexcept {
  const std::uint32_t u = bits_of(f);
  const auto sign = static_cast<std::uint16_t>((u >> 16) & 0x8000u);
  const std::uint32_t exp = (u >> 23) & 0xFFu;
  std::uint32_t man = u & 0x7FFFFFu;
  if (exp == 0xFFu) {  // inf or NaN (quiet NaN keeps a mantissa bit)
    return static_cast<std::uint16_t>(sign | 0x7C00u | (man != 0 ? 0x200u : 0u));
  }
  const int e = static_cast<int>(exp) - 127 + 15;  // re-biased exponent
  if (e >= 31) return static_cast<std::uint16_t>(sign | 0x7BFFu);  // saturate to 65504
  if (e <= 0) {
    if (e < -10) return sign;  // below half the smallest subnormal: ±0
    // Subnormal: mantissa with the implicit 1, shifted right by (14 - e) - ... and rounded.
    man |= 0x800000u;
    const auto shift = static_cast<unsigned>(14 - e);  // 24-bit mantissa -> 10-bit field
    std::uint32_t half = man >> shift;
    const std::uint32_t rem = man & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (half & 1u) != 0)) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  std::uint32_t half = (static_cast<std::uint32_t>(e) << 10) | (man >> 13);
  const std::uint32_t rem = man & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (half & 1u) != 0)) ++half;  // may carry into exp
  if (half >= 0x7C00u) return static_cast<std::uint16_t>(sign | 0x7BFFu);  // rounded past max
  return static_cast<std::uint16_t>(sign | half);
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
