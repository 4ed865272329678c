// UDP state stream (plant emulator -> omav_fc): byte layout, validation, newest-wins input.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include "drivers/udp_state/state_packet.hpp"
#include "drivers/udp_state/udp_state.hpp"
#include "tests/support/alloc_counter.hpp"

namespace us = omav::drivers::udp_state;

namespace {
omav::hal::StateMeasurement sample(std::uint32_t seq) {
  omav::hal::StateMeasurement m;
  m.seq = seq;
  m.valid = true;
  m.stamp_ns = 0x0102030405060708LL;
  m.x.p_W_m = {1.0, -2.0, 0.5};
  m.x.v_B_m_s = {0.1, 0.2, 0.3};
  m.x.q_WB = omav::Quat(0.5, 0.5, -0.5, 0.5);
  m.x.w_B_rad_s = {-1.0, 0.0, 2.0};
  return m;
}
}  // namespace

TEST(StatePacket, LayoutIsLittleEndianAtTheDocumentedOffsets) {
  std::uint8_t b[us::kStatePacketBytes];
  us::encode_state(sample(0xA1B2C3D4u), b);
  EXPECT_EQ(std::memcmp(b, "OMST", 4), 0);
  EXPECT_EQ(b[4], 1);  // version 1, little-endian
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[8], 0xD4);
  EXPECT_EQ(b[11], 0xA1);
  EXPECT_EQ(b[12], 1);  // valid
  EXPECT_EQ(b[16], 0x08);
  EXPECT_EQ(b[23], 0x01);
  // p_W.x = 1.0 = 0x3FF0000000000000 at offset 24: bytes 00 .. 00 F0 3F
  EXPECT_EQ(b[24 + 6], 0xF0);
  EXPECT_EQ(b[24 + 7], 0x3F);
  // q.w = 0.5 = 0x3FE0000000000000 at offset 72
  EXPECT_EQ(b[72 + 7], 0x3F);
  EXPECT_EQ(b[72 + 6], 0xE0);
  // w_B.z = 2.0 = 0x4000000000000000 at offset 120
  EXPECT_EQ(b[120 + 7], 0x40);
}

TEST(StatePacket, RoundTripsAndRejectsBadPackets) {
  std::uint8_t b[us::kStatePacketBytes];
  us::encode_state(sample(7), b);
  omav::hal::StateMeasurement m;
  ASSERT_TRUE(us::decode_state(b, sizeof b, m));
  EXPECT_EQ(m.seq, 7u);
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.x.p_W_m.y(), -2.0);
  EXPECT_EQ(m.x.q_WB.y(), -0.5);
  EXPECT_EQ(m.x.w_B_rad_s.z(), 2.0);
  EXPECT_FALSE(us::decode_state(b, sizeof b - 1, m));
  b[0] = 'X';
  EXPECT_FALSE(us::decode_state(b, sizeof b, m));
  auto s = sample(8);
  s.x.v_B_m_s.x() = std::nan("");
  us::encode_state(s, b);
  EXPECT_FALSE(us::decode_state(b, sizeof b, m));
}

// read_latest() drains with recvmmsg in batches of 8: a backlog of several batches, with a
// malformed datagram and a stale one inside, is drained in one call and the newest wins.
TEST(UdpState, BacklogOfSeveralBatchesIsDrainedInOneRead) {
  us::UdpStateInput in;
  std::string err;
  ASSERT_TRUE(in.open(0, &err)) << err;
  us::UdpStateSender out;
  ASSERT_TRUE(out.open(in.port(), &err)) << err;
  for (std::uint32_t s = 1; s <= 19; ++s) ASSERT_TRUE(out.send(sample(s)));
  ASSERT_TRUE(out.send(sample(4)));  // stale
  {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(in.port());
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::uint8_t junk[us::kStatePacketBytes + 40] = {};  // longer than a packet
    us::encode_state(sample(99), *reinterpret_cast<std::uint8_t(*)[us::kStatePacketBytes]>(junk));
    ASSERT_EQ(::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<sockaddr*>(&a), sizeof a),
              static_cast<ssize_t>(sizeof junk));
    ::close(fd);
  }
  ASSERT_TRUE(out.send(sample(21)));
  omav::hal::StateMeasurement m;
  ASSERT_TRUE(in.read_latest(m));
  EXPECT_EQ(m.seq, 21u);
  EXPECT_EQ(in.received(), 21u);  // 19 + stale + newest
  EXPECT_EQ(in.out_of_order(), 1u);
  EXPECT_EQ(in.malformed(), 1u);
  ASSERT_TRUE(in.read_latest(m));  // nothing new: the same newest sample again
  EXPECT_EQ(m.seq, 21u);
  EXPECT_EQ(in.received(), 21u);
}

TEST(UdpState, NewestSampleWinsAndOldOnesAreCounted) {
  us::UdpStateInput in;
  std::string err;
  ASSERT_TRUE(in.open(0, &err)) << err;
  us::UdpStateSender out;
  ASSERT_TRUE(out.open(in.port(), &err)) << err;
  omav::hal::StateMeasurement m;
  EXPECT_FALSE(in.read_latest(m));
  for (std::uint32_t s = 1; s <= 3; ++s) ASSERT_TRUE(out.send(sample(s)));
  ASSERT_TRUE(in.read_latest(m));
  EXPECT_EQ(m.seq, 3u);
  ASSERT_TRUE(out.send(sample(2)));  // late duplicate
  ASSERT_TRUE(in.read_latest(m));
  EXPECT_EQ(m.seq, 3u);
  EXPECT_EQ(in.out_of_order(), 1u);
  EXPECT_EQ(in.received(), 4u);
}

TEST(UdpState, ReadLatestNeverTouchesTheHeap) {
  us::UdpStateInput in;
  std::string err;
  ASSERT_TRUE(in.open(0, &err)) << err;
  us::UdpStateSender out;
  ASSERT_TRUE(out.open(in.port(), &err)) << err;
  omav::hal::StateMeasurement m;
  omav::test::HeapGuard g;
  for (std::uint32_t s = 1; s <= 100; ++s) {
    (void)out.send(sample(s));
    (void)in.read_latest(m);
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(m.seq, 100u);
}
