// Bit stream and float16 primitives against values worked out from the specification.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivers/dronecan/bit_stream.hpp"
#include "drivers/dronecan/float16.hpp"

namespace dc = omav::drivers::dronecan;

// Worked example from the UAVCAN v0 serialization discussion: a 5-bit length 14 followed by
// uint8 254, 253: 01110 + 11111110 + 11111101 -> 0111_0111 1111_0111 1110_1xxx.
TEST(BitStream, PacksMostSignificantBitFirst) {
  std::uint8_t b[3];
  dc::BitWriter w(b, sizeof b);
  w.put_unsigned(14, 5);
  w.put_unsigned(254, 8);
  w.put_unsigned(253, 8);
  EXPECT_FALSE(w.overflow());
  EXPECT_EQ(w.bit_length(), 21u);
  EXPECT_EQ(b[0], 0x77);
  EXPECT_EQ(b[1], 0xF7);
  EXPECT_EQ(b[2], 0xE8);
}

// A 12-bit 0xABC: little-endian bytes BC, 0A; the partial byte carries the top 4 bits 1010.
TEST(BitStream, PartialLastByteCarriesTheTopBits) {
  std::uint8_t b[2];
  dc::BitWriter w(b, sizeof b);
  w.put_unsigned(0xABC, 12);
  EXPECT_EQ(b[0], 0xBC);
  EXPECT_EQ(b[1], 0xA0);
  dc::BitReader r(b, 2);
  EXPECT_EQ(r.get_unsigned(12), 0xABCu);
  EXPECT_EQ(r.remaining_bits(), 4u);
}

TEST(BitStream, SignedValuesSignExtend) {
  std::uint8_t b[4];
  dc::BitWriter w(b, sizeof b);
  w.put_signed(-3, 7);
  w.put_signed(-131072, 18);
  dc::BitReader r(b, 4);
  EXPECT_EQ(r.get_signed(7), -3);
  EXPECT_EQ(r.get_signed(18), -131072);
}

TEST(BitStream, OverrunsAreFlaggedNotWritten) {
  std::uint8_t b[2] = {0, 0};
  dc::BitWriter w(b, 1);
  w.put_unsigned(0xFFFF, 16);
  EXPECT_TRUE(w.overflow());
  EXPECT_EQ(b[1], 0);
  dc::BitReader r(b, 1);
  (void)r.get_unsigned(9);
  EXPECT_TRUE(r.underflow());
}

// binary16: sign 1, exponent 5 (bias 15), mantissa 10.
TEST(Float16, EncodesKnownValues) {
  EXPECT_EQ(dc::float16_from_float(1.0f), 0x3C00);
  EXPECT_EQ(dc::float16_from_float(-2.0f), 0xC000);
  EXPECT_EQ(dc::float16_from_float(65504.0f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(0.333251953125f), 0x3555);   // 1.33300781 * 2^-2
  EXPECT_EQ(dc::float16_from_float(5.9604644775390625e-8f), 0x0001);  // 2^-24, smallest subnormal
  EXPECT_EQ(dc::float16_from_float(6.103515625e-05f), 0x0400);  // 2^-14, smallest normal
  EXPECT_EQ(dc::float16_from_float(-0.0f), 0x8000);
}

TEST(Float16, SaturatesFiniteOverflowButKeepsInfinityAndNan) {
  EXPECT_EQ(dc::float16_from_float(1e6f), 0x7BFF);
  EXPECT_EQ(dc::float16_from_float(-1e6f), 0xFBFF);
  EXPECT_EQ(dc::float16_from_float(std::numeric_limits<float>::infinity()), 0x7C00);
  EXPECT_TRUE(std::isnan(dc::float16_to_float(dc::float16_from_float(std::nanf("")))));
}

TEST(Float16, RoundsToNearestEven) {
  // 1 + 2^-11 is halfway between 1 (0x3C00, even) and 1 + 2^-10 (0x3C01): ties to even.
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f), 0x3C00);
  // 1 + 3*2^-11 is halfway between 0x3C01 (odd) and 0x3C02: rounds up to even.
  EXPECT_EQ(dc::float16_from_float(1.0f + 3 * 0x1p-11f), 0x3C02);
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f + 0x1p-20f), 0x3C01);
}

TEST(Float16, EveryHalfValueRoundTripsExactly) {
  for (std::uint32_t h = 0; h < 0x10000u; ++h) {
    const auto hh = static_cast<std::uint16_t>(h);
    const float f = dc::float16_to_float(hh);
    if (std::isnan(f)) continue;
    ASSERT_EQ(dc::float16_from_float(f), hh) << std::hex << h;
  }
}
