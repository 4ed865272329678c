// Bit stream primitives against values worked out from the specification.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivers/dronecan/bit_stream.hpp"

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

// float16: tests/drivers/dronecan/float16_test.cpp.
