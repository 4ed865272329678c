// UDP state stream (plant emulator -> omav_fc): byte layout, validation, newest-wins input.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "drivers/udp_state/state_packet.hpp"
#include "drivers/udp_state/udp_state.hpp"
#include "tests/support/alloc_counter.hpp"

namespace us = omav::drivers::udp_state;

namespace {
// The receive clock of every socket test below: CLOCK_MONOTONIC time 1000 s, moved by hand.
struct FakeClock final : omav::hal::Clock {
  std::int64_t t{1'000'000'000'000};
  std::int64_t now_ns() const noexcept override { return t; }
};

omav::hal::StateMeasurement sample(std::uint32_t seq, std::int64_t stamp_ns = 1'000'000'000'000) {
  omav::hal::StateMeasurement m;
  m.seq = seq;
  m.valid = true;
  m.stamp_ns = stamp_ns;
  m.x.p_W_m = {1.0, -2.0, 0.5};
  m.x.v_B_m_s = {0.1, 0.2, 0.3};
  m.x.q_WB = omav::Quat(0.5, 0.5, -0.5, 0.5);
  m.x.w_B_rad_s = {-1.0, 0.0, 2.0};
  return m;
}
}  // namespace

TEST(StatePacket, LayoutIsLittleEndianAtTheDocumentedOffsets) {
  std::uint8_t b[us::kStatePacketBytes];
  us::encode_state(sample(0xA1B2C3D4u, 0x0102030405060708LL), b);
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
  FakeClock clk;
  in.set_clock(&clk);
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
  FakeClock clk;
  in.set_clock(&clk);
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
  FakeClock clk;
  in.set_clock(&clk);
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

// ---- Robustness (issue 15): sequence jumps and restarts, plausibility, stamps, source. ----
namespace {
constexpr std::int64_t kT0 = 1'000'000'000'000;  // FakeClock's start

// An input on an ephemeral loopback port read with a FakeClock, and a sender to it.
struct Link {
  FakeClock clk;
  us::UdpStateInput in;
  us::UdpStateSender out;
  explicit Link(const us::UdpStateParams& p = {}) {
    in.set_clock(&clk);
    std::string err;
    EXPECT_TRUE(in.open(0, p, &err)) << err;
    EXPECT_TRUE(out.open(in.port(), &err)) << err;
  }
  // Send one sample and return the seq read_latest() then reports (0 if none).
  std::uint32_t send_read(const omav::hal::StateMeasurement& m) {
    EXPECT_TRUE(out.send(m));
    omav::hal::StateMeasurement r;
    return in.read_latest(r) ? r.seq : 0u;
  }
  std::uint32_t send_read(std::uint32_t seq) { return send_read(sample(seq, clk.t)); }
  // Every well-formed datagram ends in exactly one counter.
  void expect_balanced() const {
    const auto& c = in.counters();
    EXPECT_EQ(c.received.load(), c.accepted + c.out_of_order + c.implausible_position + c.implausible_velocity +
                                     c.implausible_rate + c.implausible_quaternion + c.stamp_future +
                                     c.stamp_too_old);
  }
};
}  // namespace

// The attack of issue 15: one datagram with seq = latest + 2^30, then 200 genuine samples.
// Before: all 200 were out_of_order and the injected pose was returned. Now the jump is held
// (never returned) and every genuine sample is used at once.
TEST(UdpStateSeq, BogusJumpIsNotFollowedAndTheNextGenuineSampleIsUsed) {
  Link l;
  for (std::uint32_t s = 1; s <= 10; ++s) ASSERT_EQ(l.send_read(s), s);
  auto bogus = sample(10u + (1u << 30), kT0);
  bogus.x.p_W_m = {50.0, 50.0, 50.0};
  EXPECT_EQ(l.send_read(bogus), 10u) << "the jump is held, not used";
  for (std::uint32_t s = 11; s <= 210; ++s) {
    omav::hal::StateMeasurement r;
    ASSERT_TRUE(l.out.send(sample(s, l.clk.t)));
    ASSERT_TRUE(l.in.read_latest(r));
    ASSERT_EQ(r.seq, s);
    ASSERT_EQ(r.x.p_W_m.x(), 1.0);
  }
  const auto& c = l.in.counters();
  EXPECT_EQ(c.out_of_order.load(), 1u);
  EXPECT_EQ(c.accepted.load(), 210u);
  EXPECT_EQ(c.resyncs.load(), 0u);
  l.expect_balanced();
}

// Two bogus datagrams that continue each other are still only a chain of 2 < K = 3: held.
TEST(UdpStateSeq, AShortChainOfJumpedSamplesIsHeld) {
  Link l;
  ASSERT_EQ(l.send_read(5), 5u);
  EXPECT_EQ(l.send_read(1000u), 5u);
  EXPECT_EQ(l.send_read(1001u), 5u);
  EXPECT_EQ(l.send_read(6), 6u);
  EXPECT_EQ(l.in.counters().out_of_order.load(), 2u);
}

// A bogus sample that arrives first is accepted (nothing to compare with); the genuine stream
// then takes over at its 3rd sample (K = SeqParams::confirm = 3).
TEST(UdpStateSeq, AnAcceptedBogusSampleIsOvercomeAtTheThirdGenuineSample) {
  Link l;
  ASSERT_EQ(l.send_read(1u << 30), 1u << 30);
  EXPECT_EQ(l.send_read(1), 1u << 30);
  EXPECT_EQ(l.send_read(2), 1u << 30);
  EXPECT_EQ(l.send_read(3), 3u);
  EXPECT_EQ(l.send_read(4), 4u);
  EXPECT_EQ(l.in.counters().resyncs.load(), 1u);
  EXPECT_EQ(l.in.counters().out_of_order.load(), 2u);
  l.expect_balanced();
}

// A sender that restarts (seq back to 1) without a pause: its 3rd sample is used. Before, it
// was ignored for good.
TEST(UdpStateSeq, SenderRestartIsFollowedAtItsThirdSample) {
  Link l;
  for (std::uint32_t s = 1; s <= 100; ++s) ASSERT_EQ(l.send_read(s), s);
  EXPECT_EQ(l.send_read(1), 100u);
  EXPECT_EQ(l.send_read(2), 100u);
  EXPECT_EQ(l.send_read(3), 3u);
  for (std::uint32_t s = 4; s <= 50; ++s) ASSERT_EQ(l.send_read(s), s);
  EXPECT_EQ(l.in.counters().resyncs.load(), 1u);
  EXPECT_EQ(l.in.counters().out_of_order.load(), 2u);
}

// Restart after a pause longer than the max age (the old sample has expired): at once.
TEST(UdpStateSeq, SenderRestartAfterAGapIsFollowedAtOnce) {
  Link l;
  for (std::uint32_t s = 1; s <= 100; ++s) ASSERT_EQ(l.send_read(s), s);
  l.clk.t += us::StampLimits{}.max_age_ns + 1;
  EXPECT_EQ(l.send_read(1), 1u);
  EXPECT_EQ(l.in.counters().resyncs.load(), 1u);
  EXPECT_EQ(l.in.counters().out_of_order.load(), 0u);
}

// Restart at exactly the max age: not yet expired, so the K rule applies.
TEST(UdpStateSeq, AtExactlyTheMaxAgeTheOldSampleStillCounts) {
  Link l;
  ASSERT_EQ(l.send_read(100), 100u);
  l.clk.t += us::StampLimits{}.max_age_ns;
  EXPECT_EQ(l.send_read(1), 100u);
}

TEST(UdpStateSeq, ForwardStepsUpToTheWindowAreAcceptedAndLargerOnesNeedConfirming) {
  Link l;
  ASSERT_EQ(l.send_read(1), 1u);
  EXPECT_EQ(l.send_read(201), 201u);  // +200 = window
  EXPECT_EQ(l.send_read(402), 201u);  // +201: held
  EXPECT_EQ(l.send_read(403), 201u);
  EXPECT_EQ(l.send_read(404), 404u);  // chain of 3: confirmed
  EXPECT_EQ(l.send_read(0xFFFFFFFFu), 404u);  // wrap-around arithmetic: far behind
  EXPECT_EQ(l.in.counters().resyncs.load(), 1u);
}

TEST(UdpStateSeq, SeqWrapsAroundFrom2To32) {
  Link l;
  ASSERT_EQ(l.send_read(0xFFFFFFFEu), 0xFFFFFFFEu);
  EXPECT_EQ(l.send_read(0xFFFFFFFFu), 0xFFFFFFFFu);
  EXPECT_EQ(l.send_read(0u), 0u);
  EXPECT_EQ(l.send_read(1u), 1u);
  EXPECT_EQ(l.in.counters().out_of_order.load(), 0u);
}

// Each implausible class is rejected, counted under its reason, and the previous genuine sample
// stays the newest.
TEST(UdpStatePlausibility, EachImplausibleValueIsRejectedAndCountedByReason) {
  Link l;
  ASSERT_EQ(l.send_read(1), 1u);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t seq = 2;
  const auto reject = [&](auto edit, const std::atomic<std::uint64_t>& counter, const char* what) {
    auto m = sample(seq++, l.clk.t);
    edit(m.x);
    const auto before = counter.load();
    EXPECT_EQ(l.send_read(m), 1u) << what;
    EXPECT_EQ(counter.load(), before + 1) << what;
  };
  const auto& c = l.in.counters();
  using X = omav::RigidBodyState;
  reject([](X& x) { x.p_W_m.x() = 1e308; }, c.implausible_position, "p 1e308");
  reject([](X& x) { x.p_W_m = {1e200, 1e200, 1e200}; }, c.implausible_position, "p 1e200 (|p|^2 = inf)");
  reject([](X& x) { x.p_W_m.y() = 1001.0; }, c.implausible_position, "p 1001 m");
  reject([nan](X& x) { x.p_W_m.z() = nan; }, c.implausible_position, "p NaN");
  reject([inf](X& x) { x.p_W_m.z() = -inf; }, c.implausible_position, "p -inf");
  reject([](X& x) { x.v_B_m_s = {30.0, 30.0, 30.0}; }, c.implausible_velocity, "|v| 52 m/s");
  reject([nan](X& x) { x.v_B_m_s.x() = nan; }, c.implausible_velocity, "v NaN");
  reject([](X& x) { x.w_B_rad_s.z() = 36.0; }, c.implausible_rate, "w 36 rad/s");
  reject([inf](X& x) { x.w_B_rad_s.y() = inf; }, c.implausible_rate, "w inf");
  reject([](X& x) { x.q_WB = omav::Quat(0, 0, 0, 0); }, c.implausible_quaternion, "q zero");
  reject([inf](X& x) { x.q_WB = omav::Quat(inf, 0, 0, 0); }, c.implausible_quaternion, "|q| inf");
  reject([nan](X& x) { x.q_WB = omav::Quat(1, nan, 0, 0); }, c.implausible_quaternion, "q NaN");
  reject([](X& x) { x.q_WB = omav::Quat(1.06, 0, 0, 0); }, c.implausible_quaternion, "|q| 1.06");
  reject([](X& x) { x.q_WB = omav::Quat(0.94, 0, 0, 0); }, c.implausible_quaternion, "|q| 0.94");
  EXPECT_EQ(c.implausible_position.load(), 5u);
  EXPECT_EQ(c.implausible_velocity.load(), 2u);
  EXPECT_EQ(c.implausible_rate.load(), 2u);
  EXPECT_EQ(c.implausible_quaternion.load(), 5u);
  EXPECT_EQ(c.malformed.load(), 0u) << "NaN/inf are counted by their field, not as malformed";
  // Just inside every limit: used.
  auto m = sample(seq++, l.clk.t);
  m.x.p_W_m = {0.0, 999.0, 0.0};
  m.x.v_B_m_s = {0.0, 0.0, -49.0};
  m.x.w_B_rad_s = {34.0, 0.0, 0.0};
  m.x.q_WB = omav::Quat(1.04, 0, 0, 0);
  EXPECT_EQ(l.send_read(m), m.seq);
  l.expect_balanced();
}

TEST(UdpStatePlausibility, LimitsAreParameters) {
  us::UdpStateParams p;
  p.limits.max_position_m = 5.0;
  p.limits.max_quat_norm_error = 0.2;
  Link l(p);
  auto m = sample(1, l.clk.t);
  m.x.p_W_m = {0.0, 0.0, 6.0};
  EXPECT_EQ(l.send_read(m), 0u);
  m.seq = 2;
  m.x.p_W_m = {0.0, 0.0, 4.0};
  m.x.q_WB = omav::Quat(1.15, 0, 0, 0);
  EXPECT_EQ(l.send_read(m), 2u);
  EXPECT_EQ(l.in.counters().implausible_position.load(), 1u);
}

// Stamps against the receive clock (age = now − stamp): future beyond 2 ms and older than
// 100 ms are rejected; the limits themselves are accepted; extremes do not overflow.
TEST(UdpStateStamp, FutureOldAndExtremeStampsAreRejectedAndCounted) {
  Link l;
  const std::int64_t now = l.clk.t;
  const us::StampLimits lim;
  std::uint32_t seq = 1;
  const auto read = [&](std::int64_t stamp) { return l.send_read(sample(seq++, stamp)); };
  EXPECT_EQ(read(now + lim.future_tolerance_ns + 1), 0u);
  EXPECT_EQ(read(now - lim.max_age_ns - 1), 0u);
  EXPECT_EQ(read(INT64_MAX), 0u);
  EXPECT_EQ(read(INT64_MIN), 0u);
  EXPECT_EQ(read(-5), 0u);
  EXPECT_EQ(read(now + 3'600'000'000'000), 0u);  // 1 h ahead (issue 15, item 1)
  const auto& c = l.in.counters();
  EXPECT_EQ(c.stamp_future.load(), 3u);
  EXPECT_EQ(c.stamp_too_old.load(), 3u);
  EXPECT_EQ(read(now + lim.future_tolerance_ns), 7u);
  EXPECT_EQ(read(now - lim.max_age_ns), 8u);
  EXPECT_EQ(read(INT64_MAX), 8u) << "a future stamp after a good sample: the good one stays";
  l.expect_balanced();
}

TEST(UdpStateStamp, TolerancesAreParameters) {
  us::UdpStateParams p;
  p.stamp.future_tolerance_ns = 0;
  p.stamp.max_age_ns = 1'000;
  Link l(p);
  EXPECT_EQ(l.send_read(sample(1, l.clk.t + 1)), 0u);
  EXPECT_EQ(l.send_read(sample(2, l.clk.t - 1'001)), 0u);
  EXPECT_EQ(l.send_read(sample(3, l.clk.t - 1'000)), 3u);
}

// Without an injected clock the receive time is CLOCK_MONOTONIC itself.
TEST(UdpStateStamp, TheDefaultClockIsMonotonic) {
  us::UdpStateInput in;
  us::UdpStateSender out;
  std::string err;
  ASSERT_TRUE(in.open(0, &err)) << err;
  ASSERT_TRUE(out.open(in.port(), &err)) << err;
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  const std::int64_t now = static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
  omav::hal::StateMeasurement r;
  ASSERT_TRUE(out.send(sample(1, INT64_MAX)));
  ASSERT_TRUE(out.send(sample(2, -5)));
  ASSERT_TRUE(out.send(sample(3, INT64_MIN)));
  EXPECT_FALSE(in.read_latest(r));
  ASSERT_TRUE(out.send(sample(4, now)));
  ASSERT_TRUE(in.read_latest(r));
  EXPECT_EQ(r.seq, 4u);
  EXPECT_EQ(in.counters().stamp_future.load(), 1u);
  EXPECT_EQ(in.counters().stamp_too_old.load(), 2u);
}

namespace {
// A UDP socket bound to addr:0 (any 127/8 address is local on Linux); its port via *port.
int bound_socket(const char* addr, std::uint16_t* port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, addr, &a.sin_addr);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return fd;
}
bool send_from(int fd, std::uint16_t to_port, const omav::hal::StateMeasurement& m) {
  std::uint8_t b[us::kStatePacketBytes];
  us::encode_state(m, b);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(to_port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return ::sendto(fd, b, sizeof b, 0, reinterpret_cast<sockaddr*>(&a), sizeof a) == static_cast<ssize_t>(sizeof b);
}
}  // namespace

TEST(UdpStateSource, OnlyTheConfiguredAddressAndPortAreAccepted) {
  std::uint16_t good_port = 0, other_port = 0, far_port = 0;
  const int good = bound_socket("127.0.0.1", &good_port);
  const int other = bound_socket("127.0.0.1", &other_port);  // same address, other port
  const int far = bound_socket("127.0.0.2", &far_port);      // other address
  ASSERT_GE(good, 0);
  ASSERT_GE(other, 0);
  ASSERT_GE(far, 0);
  us::UdpStateParams p;
  std::string err;
  ASSERT_TRUE(us::parse_source("127.0.0.1:" + std::to_string(good_port), p.source, &err)) << err;
  Link l(p);
  omav::hal::StateMeasurement r;
  ASSERT_TRUE(send_from(other, l.in.port(), sample(1, l.clk.t)));
  ASSERT_TRUE(send_from(far, l.in.port(), sample(2, l.clk.t)));
  EXPECT_FALSE(l.in.read_latest(r));
  ASSERT_TRUE(send_from(good, l.in.port(), sample(3, l.clk.t)));
  ASSERT_TRUE(send_from(other, l.in.port(), sample(4, l.clk.t)));
  ASSERT_TRUE(l.in.read_latest(r));
  EXPECT_EQ(r.seq, 3u);
  EXPECT_EQ(l.in.counters().wrong_source.load(), 3u);
  EXPECT_EQ(l.in.counters().received.load(), 1u);
  ::close(good);
  ::close(other);
  ::close(far);
}

TEST(UdpStateSource, AnAddressWithoutPortAcceptsEveryPortOfIt) {
  std::uint16_t a_port = 0, b_port = 0;
  const int a = bound_socket("127.0.0.2", &a_port);
  const int b = bound_socket("127.0.0.1", &b_port);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  us::UdpStateParams p;
  ASSERT_TRUE(us::parse_source("127.0.0.2", p.source, nullptr));
  Link l(p);
  omav::hal::StateMeasurement r;
  ASSERT_TRUE(send_from(b, l.in.port(), sample(1, l.clk.t)));
  ASSERT_TRUE(send_from(a, l.in.port(), sample(2, l.clk.t)));
  ASSERT_TRUE(l.in.read_latest(r));
  EXPECT_EQ(r.seq, 2u);
  EXPECT_EQ(l.in.counters().wrong_source.load(), 1u);
  ::close(a);
  ::close(b);
}

TEST(UdpStateSource, ParseSourceAcceptsAnyAddressAndAddressPortOnly) {
  us::SourceFilter f;
  ASSERT_TRUE(us::parse_source("any", f, nullptr));
  EXPECT_TRUE(f.any);
  ASSERT_TRUE(us::parse_source("127.0.0.1:47801", f, nullptr));
  EXPECT_FALSE(f.any);
  EXPECT_EQ(f.addr_host, 0x7F000001u);
  EXPECT_EQ(f.port, 47801);
  ASSERT_TRUE(us::parse_source("10.1.2.3", f, nullptr));
  EXPECT_EQ(f.addr_host, 0x0A010203u);
  EXPECT_EQ(f.port, 0);
  for (const char* bad : {"", "localhost", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0.1:12a",
                          "127.0.0.1:-1", "1.2.3", "::1"}) {
    std::string err;
    EXPECT_FALSE(us::parse_source(bad, f, &err)) << bad;
    EXPECT_NE(err.find("expected any, A.B.C.D or A.B.C.D:PORT"), std::string::npos) << err;
  }
}

TEST(UdpState, CheckingNeverTouchesTheHeap) {
  us::UdpStateParams p;
  ASSERT_TRUE(us::parse_source("127.0.0.1", p.source, nullptr));
  Link l(p);
  omav::hal::StateMeasurement r;
  omav::test::HeapGuard g;
  for (std::uint32_t s = 1; s <= 50; ++s) {
    auto m = sample(s % 7 == 0 ? 1u << 31 : s, s % 5 == 0 ? INT64_MAX : l.clk.t);
    if (s % 3 == 0) m.x.q_WB = omav::Quat(0, 0, 0, 0);
    (void)l.out.send(m);
    (void)l.in.read_latest(r);
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_GT(l.in.counters().accepted.load(), 0u);
  EXPECT_GT(l.in.counters().implausible_quaternion.load(), 0u);
}
