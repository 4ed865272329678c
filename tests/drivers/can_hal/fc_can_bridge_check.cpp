// omav_fc --hal can glue (app/omav_fc/can_bridge): the UDP state input moves the sender's
// CLOCK_MONOTONIC stamps into the runtime's time base and delivers nothing before it is
// bound, without heap after start-up; the CanHal clock is CLOCK_MONOTONIC; a missing CAN
// interface is a clear start-up error. No vcan needed.
#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <thread>

#include "app/omav_fc/can_bridge.hpp"
#include "tests/support/alloc_counter.hpp"

namespace {

using omav::drivers::udp_state::UdpStateInput;
using omav::drivers::udp_state::UdpStateSender;

// The UDP input's receive clock (CLOCK_MONOTONIC time base), set next to each sample's stamp
// so the input's stamp check passes.
struct SettableClock final : omav::hal::Clock {
  std::int64_t t{0};
  std::int64_t now_ns() const noexcept override { return t; }
};

using FixedTimeBase = omav::hal::TimeBase;

omav::hal::StateMeasurement sample(std::int64_t stamp_ns, std::uint32_t seq) {
  omav::hal::StateMeasurement m;
  m.stamp_ns = stamp_ns;
  m.seq = seq;
  m.valid = true;
  m.x.p_W_m = omav::Vec3(1.5, -2.0, 3.25);
  return m;
}

// Loopback datagrams are delivered synchronously, but allow the scheduler a moment.
bool read_eventually(omav::hal::StateInput& in, omav::hal::StateMeasurement& out, std::uint32_t seq) {
  for (int i = 0; i < 200; ++i) {
    if (in.read_latest(out) && out.seq == seq) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST(FcCanBridge, StateStampsMoveFromSenderMonotonicToRuntimeTime) {
  UdpStateInput udp;
  SettableClock rx_clock;
  udp.set_clock(&rx_clock);
  std::string err;
  ASSERT_TRUE(udp.open(0, &err)) << err;
  UdpStateSender tx;
  ASSERT_TRUE(tx.open(udp.port(), &err)) << err;
  omav::fc::RuntimeStateInput in(udp);
  FixedTimeBase tb;
  tb.t0_mono_ns = 2'000'000'000;

  rx_clock.t = 5'000'000'123;
  ASSERT_TRUE(tx.send(sample(5'000'000'123, 1)));
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  omav::hal::StateMeasurement out;
  EXPECT_FALSE(in.read_latest(out)) << "unbound: the runtime's t0 is unknown, nothing may pass";

  in.bind(tb);
  ASSERT_TRUE(read_eventually(in, out, 1));
  EXPECT_EQ(out.stamp_ns, 3'000'000'123);  // 5.000000123 s − 2 s
  EXPECT_TRUE(out.valid);
  EXPECT_DOUBLE_EQ(out.x.p_W_m.z(), 3.25);

  // Reading the same sample again converts the copy, not the stored sample, again.
  ASSERT_TRUE(in.read_latest(out));
  EXPECT_EQ(out.stamp_ns, 3'000'000'123);
}

TEST(FcCanBridge, StateReadIsHeapFree) {
  UdpStateInput udp;
  SettableClock rx_clock;
  udp.set_clock(&rx_clock);
  std::string err;
  ASSERT_TRUE(udp.open(0, &err)) << err;
  UdpStateSender tx;
  ASSERT_TRUE(tx.open(udp.port(), &err)) << err;
  omav::fc::RuntimeStateInput in(udp);
  FixedTimeBase tb;
  tb.t0_mono_ns = 1000;
  in.bind(tb);
  omav::hal::StateMeasurement out;
  std::size_t got = 0;
  omav::test::HeapGuard g;
  for (std::uint32_t k = 1; k <= 100; ++k) {
    rx_clock.t = 1000 + 5'000'000 * static_cast<std::int64_t>(k);
    tx.send(sample(rx_clock.t, k));
    if (read_eventually(in, out, k) && out.stamp_ns == 5'000'000 * static_cast<std::int64_t>(k)) ++got;
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(got, 100u);
}

TEST(FcCanBridge, ClockIsAbsoluteMonotonic) {
  timespec a{}, b{};
  clock_gettime(CLOCK_MONOTONIC, &a);
  const std::int64_t c = omav::runtime::MonotonicClock{}.now_ns();
  clock_gettime(CLOCK_MONOTONIC, &b);
  const std::int64_t na = static_cast<std::int64_t>(a.tv_sec) * 1'000'000'000 + a.tv_nsec;
  const std::int64_t nb = static_cast<std::int64_t>(b.tv_sec) * 1'000'000'000 + b.tv_nsec;
  EXPECT_GE(c, na);
  EXPECT_LE(c, nb);
}

TEST(FcCanBridge, CommandClockIsTheTickReleaseOnMonotonic) {
  FixedTimeBase tb;
  omav::fc::CommandMonotonicClock cc;
  omav::hal::ActuatorCommand c;
  c.stamp_ns = 5'000'000;  // runtime tick time 5 ms
  EXPECT_EQ(cc.now_ns(c), -1) << "unbound: the HAL must read its clock";
  cc.bind(tb);
  EXPECT_EQ(cc.now_ns(c), -1) << "t0 unknown yet (0)";
  tb.t0_mono_ns = 123'000'000'000;
  EXPECT_EQ(cc.now_ns(c), 123'005'000'000);
  c.stamp_ns = 0;
  EXPECT_EQ(cc.now_ns(c), -1) << "unstamped command";
}

TEST(FcCanBridge, MissingInterfaceIsAClearError) {
  omav::fc::CanBridge bridge;
  omav::config::CanConfig cfg;
  std::string err, warn;
  EXPECT_FALSE(bridge.open(cfg, "omavnocan0", 0, &err, &warn));
  EXPECT_NE(err.find("CAN interface 'omavnocan0' does not exist"), std::string::npos) << err;
}

}  // namespace
