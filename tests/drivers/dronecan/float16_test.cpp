// float16 (IEEE binary16) conversion against libcanard's rule (issue 15): round to nearest,
// ties away from zero; NaN -> 0x7FFF (negative NaN 0xFFFF); ±inf -> ±inf; the raw conversion
// overflows to ±inf from |x| >= 65520, the saturated one (DSDL default) gives ±65504.
// Golden values are derived by hand below; the sweeps compare with a reference written here
// in double arithmetic (frexp/ldexp/floor), independent of the bit manipulation under test.
//
// binary16: sign 1 bit, exponent 5 bits (bias 15), mantissa 10 bits; value of a normal
// (E, M) = 2^(E-15) · (1 + M/1024); of a subnormal (E = 0) = M · 2^-24.
// float32: exponent 8 bits (bias 127), mantissa 23 bits: for a float16-normal x the top 10
// mantissa bits are M, bit 12 is the half-ULP bit and bits 0..11 lie below it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "drivers/dronecan/float16.hpp"

namespace dc = omav::drivers::dronecan;

namespace {
float from_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// Reference (raw, libcanard semantics) in double arithmetic.
std::uint16_t reference_raw(float f) {
  const std::uint16_t sign = std::signbit(f) ? 0x8000 : 0;
  if (std::isnan(f)) return static_cast<std::uint16_t>(sign | 0x7FFF);
  const double a = std::fabs(static_cast<double>(f));
  if (std::isinf(a)) return static_cast<std::uint16_t>(sign | 0x7C00);
  if (a < std::ldexp(1.0, -14)) {  // subnormal range: units of 2^-24
    const double n = std::floor(std::ldexp(a, 24) + 0.5);  // half away from zero (a >= 0)
    return static_cast<std::uint16_t>(sign | static_cast<std::uint16_t>(n));  // 1024 = smallest normal
  }
  int e2 = 0;
  (void)std::frexp(a, &e2);  // a = m · 2^e2, m in [0.5, 1)
  int e = e2 - 1;            // a in [2^e, 2^(e+1))
  double n = std::floor(std::ldexp(a, 10 - e) + 0.5);  // in [1024, 2048]
  if (n == 2048.0) {
    n = 1024.0;
    ++e;
  }
  if (e > 15) return static_cast<std::uint16_t>(sign | 0x7C00);
  return static_cast<std::uint16_t>(sign | ((e + 15) << 10) | (static_cast<int>(n) - 1024));
}
std::uint16_t reference_saturated(float f) {
  if (std::isfinite(f) && std::fabs(f) > 65504.0f) return std::signbit(f) ? 0xFBFF : 0x7BFF;
  return reference_raw(f);
}
}  // namespace

// Zero: every field 0. -0: only the sign bit.
TEST(Float16, ZeroesKeepTheirSign) {
  EXPECT_EQ(dc::float16_from_float_raw(0.0f), 0x0000);
  EXPECT_EQ(dc::float16_from_float_raw(-0.0f), 0x8000);
  EXPECT_EQ(dc::float16_from_float(-0.0f), 0x8000);
}

// Exact values: 1 = 2^0 -> E 15 = 0x3C00; -2 -> sign, E 16 = 0xC000; 65504 = 2^15 · (1 +
// 1023/1024) -> E 30, M 0x3FF = 0x7BFF; 1/3 ≈ 0.333251953125 = 2^-2 · (1 + 341/1024) -> E 13,
// M 0x155 = 0x3555; 2^-14 (smallest normal) -> E 1 = 0x0400; 2^-24 (smallest subnormal) -> 1;
// 1023 · 2^-24 (largest subnormal) -> 0x03FF.
TEST(Float16, ExactValuesEncodeExactly) {
  EXPECT_EQ(dc::float16_from_float(1.0f), 0x3C00);
  EXPECT_EQ(dc::float16_from_float(-2.0f), 0xC000);
  EXPECT_EQ(dc::float16_from_float(65504.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(0.333251953125f), 0x3555);
  EXPECT_EQ(dc::float16_from_float(0x1p-14f), 0x0400);
  EXPECT_EQ(dc::float16_from_float(0x1p-24f), 0x0001);
  EXPECT_EQ(dc::float16_from_float(1023 * 0x1p-24f), 0x03FF);
}

// Ties: the float32 half-ULP bit set and nothing below it. Away from zero on the magnitude,
// so the result differs from ties-to-even exactly when the lower neighbour is even.
TEST(Float16, TiesRoundAwayFromZero) {
  // 1 + 2^-11: between 0x3C00 (even) and 0x3C01: away -> 0x3C01 (to-even would give 0x3C00).
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f), 0x3C01);
  EXPECT_EQ(dc::float16_from_float(-(1.0f + 0x1p-11f)), 0xBC01);
  // 1 + 3·2^-11: between 0x3C01 and 0x3C02: away -> 0x3C02 (to-even agrees).
  EXPECT_EQ(dc::float16_from_float(1.0f + 3 * 0x1p-11f), 0x3C02);
  // Just below / above the tie: nearest.
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f - 0x1p-23f), 0x3C00);
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f + 0x1p-23f), 0x3C01);
  // 2049: ULP at 2^11 is 2, so between 2048 (E 26: 0x6800) and 2050 (0x6801): -> 0x6801.
  EXPECT_EQ(dc::float16_from_float(2049.0f), 0x6801);
  // Carry into the exponent: 2 - 2^-23 (M all ones, half bit set) -> 2.0 = 0x4000.
  EXPECT_EQ(dc::float16_from_float(2.0f - 0x1p-23f), 0x4000);
  // Subnormal ties: 2^-25 between 0 and 2^-24 -> 0x0001 (to-even: 0); 5·2^-25 between 2 and 3
  // units -> 3 (to-even: 2); 3·2^-25 between 1 and 2 -> 2 (to-even agrees).
  EXPECT_EQ(dc::float16_from_float(0x1p-25f), 0x0001);
  EXPECT_EQ(dc::float16_from_float(-0x1p-25f), 0x8001);
  EXPECT_EQ(dc::float16_from_float(5 * 0x1p-25f), 0x0003);
  EXPECT_EQ(dc::float16_from_float(3 * 0x1p-25f), 0x0002);
  // Subnormal -> normal boundary: 2^-14 - 2^-25 lies between 0x03FF and 0x0400: -> 0x0400.
  EXPECT_EQ(dc::float16_from_float(0x1p-14f - 0x1p-25f), 0x0400);
  // Below half the smallest subnormal: 0. The float32 just below 2^-25, and float32 subnormals.
  EXPECT_EQ(dc::float16_from_float(std::nextafter(0x1p-25f, 0.0f)), 0x0000);
  EXPECT_EQ(dc::float16_from_float(from_bits(0x00000001u)), 0x0000);
  EXPECT_EQ(dc::float16_from_float(from_bits(0x80000001u)), 0x8000);
}

// Range top: ULP at 2^15 is 32, so 65504 + 16 = 65520 is the tie between 65504 and 65536
// (= 2^16, beyond the format): below it -> 65504, from it on -> overflow.
TEST(Float16, OverflowIsInfinityRawAndMaxSaturated) {
  EXPECT_EQ(dc::float16_from_float_raw(65519.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float_raw(-65519.0f), 0xFBFF);  // libcanard's own test value
  EXPECT_EQ(dc::float16_from_float_raw(65520.0f), 0x7C00);
  EXPECT_EQ(dc::float16_from_float_raw(70000.0f), 0x7C00);
  EXPECT_EQ(dc::float16_from_float_raw(-std::numeric_limits<float>::max()), 0xFC00);
  EXPECT_EQ(dc::float16_from_float(65519.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(65520.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(70000.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(-1e6f), 0xFBFF);
  EXPECT_EQ(dc::float16_from_float(std::numeric_limits<float>::max()), 0x7BFF);
}

TEST(Float16, InfinityStaysInfinity) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(dc::float16_from_float(inf), 0x7C00);
  EXPECT_EQ(dc::float16_from_float(-inf), 0xFC00);
  EXPECT_EQ(dc::float16_from_float_raw(inf), 0x7C00);
  EXPECT_EQ(dc::float16_from_float_raw(-inf), 0xFC00);
}

// Every NaN (quiet, signalling, any payload) -> all exponent and mantissa bits: 0x7FFF, with
// the sign: 0xFFFF (not the canonical quiet NaN 0x7E00).
TEST(Float16, NanIs7FFFWithItsSign) {
  for (std::uint32_t u : {0x7FC00000u, 0x7F800001u, 0x7FFFFFFFu, 0x7FA00000u}) {
    EXPECT_EQ(dc::float16_from_float(from_bits(u)), 0x7FFF) << std::hex << u;
    EXPECT_EQ(dc::float16_from_float(from_bits(u | 0x80000000u)), 0xFFFF) << std::hex << u;
  }
  EXPECT_TRUE(std::isnan(dc::float16_to_float(0x7FFF)));
  EXPECT_TRUE(std::signbit(dc::float16_to_float(0xFFFF)));
}

TEST(Float16, EveryHalfValueRoundTripsExactly) {
  for (std::uint32_t h = 0; h < 0x10000u; ++h) {
    const auto hh = static_cast<std::uint16_t>(h);
    const float f = dc::float16_to_float(hh);
    if (std::isnan(f)) {
      ASSERT_EQ(dc::float16_from_float(f), (hh & 0x8000u) | 0x7FFFu) << std::hex << h;
      continue;
    }
    // The decoded value, by the format's definition.
    const unsigned e = (h >> 10) & 0x1Fu, m = h & 0x3FFu;
    const double v = e == 31 ? std::numeric_limits<double>::infinity()
                             : (e == 0 ? std::ldexp(m, -24) : std::ldexp(1.0 + m / 1024.0, static_cast<int>(e) - 15));
    ASSERT_EQ(static_cast<double>(f), (h & 0x8000u) ? -v : v) << std::hex << h;
    ASSERT_EQ(dc::float16_from_float(f), hh) << std::hex << h;
  }
}

// Every tie class: for each pair of neighbours (h, h+1) of the positive float16 range, the
// midpoint and the float32s on either side of it, both signs, against the rule.
TEST(Float16, EveryMidpointAndItsNeighboursFollowTheRule) {
  for (std::uint32_t h = 0; h < 0x7C00u; ++h) {
    const double lo = static_cast<double>(dc::float16_to_float(static_cast<std::uint16_t>(h)));
    const double hi = h == 0x7BFFu ? 65536.0 : static_cast<double>(dc::float16_to_float(static_cast<std::uint16_t>(h + 1)));
    const float mid = static_cast<float>((lo + hi) / 2);  // exact: 12 significant bits at most
    ASSERT_EQ(static_cast<double>(mid), (lo + hi) / 2);
    const auto up = static_cast<std::uint16_t>(h + 1);  // 0x7C00 (inf) above 65504 for raw
    for (const float s : {1.0f, -1.0f}) {
      const auto sb = static_cast<std::uint16_t>(s < 0 ? 0x8000u : 0u);
      ASSERT_EQ(dc::float16_from_float_raw(s * mid), sb | up) << std::hex << h;
      ASSERT_EQ(dc::float16_from_float_raw(s * std::nextafter(mid, 0.0f)), sb | h) << std::hex << h;
      ASSERT_EQ(dc::float16_from_float_raw(s * std::nextafter(mid, 1e30f)), sb | up) << std::hex << h;
    }
  }
}

// Sweeps against the double-arithmetic reference: (a) every exponent and sign with every
// pattern of the 14 low mantissa bits (the half-ULP bit and all below, for every float16
// position of them) under 4 high-bit patterns: 33.5 M values; (b) every 251st bit pattern.
TEST(Float16, MatchesTheDoubleArithmeticReferenceOverSweeps) {
  std::uint64_t n = 0;
  for (std::uint32_t se = 0; se < 512; ++se) {
    for (std::uint32_t hi : {0x000u, 0x155u, 0x1AAu, 0x1FFu}) {
      for (std::uint32_t lo = 0; lo < (1u << 14); ++lo) {
        const std::uint32_t u = (se << 23) | (hi << 14) | lo;
        const float f = from_bits(u);
        ASSERT_EQ(dc::float16_from_float_raw(f), reference_raw(f)) << std::hex << u;
        ASSERT_EQ(dc::float16_from_float(f), reference_saturated(f)) << std::hex << u;
        ++n;
      }
    }
  }
  for (std::uint64_t u = 0; u <= 0xFFFFFFFFull; u += 251) {
    const float f = from_bits(static_cast<std::uint32_t>(u));
    ASSERT_EQ(dc::float16_from_float_raw(f), reference_raw(f)) << std::hex << u;
    ASSERT_EQ(dc::float16_from_float(f), reference_saturated(f)) << std::hex << u;
    ++n;
  }
  EXPECT_GT(n, 50'000'000u);
}
