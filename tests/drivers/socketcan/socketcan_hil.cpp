// SocketCAN driver on a real kernel CAN stack (run inside tools/vcan-run: needs vcan0 and
// root for `ip link`). Not a *_test.cpp on purpose: it cannot run without vcan, so ctest runs
// it only through tools/vcan-run (tests.cmake).
#include <gtest/gtest.h>
#include <time.h>

#include <cstdlib>
#include <string>

#include "drivers/socketcan/socketcan.hpp"
#include "tests/support/alloc_counter.hpp"

namespace sc = omav::drivers::socketcan;
namespace dc = omav::drivers::dronecan;

namespace {
const char* kIf = "vcan0";

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

dc::CanFrame frame(std::uint16_t type, std::uint8_t node, std::uint8_t byte) {
  dc::CanFrame f;
  f.id = (16u << 24) | (static_cast<std::uint32_t>(type) << 8) | node;
  f.dlc = 2;
  f.data[0] = byte;
  f.data[1] = 0xC0;
  return f;
}

bool receive_within(sc::SocketCan& s, dc::CanFrame& f, int ms) {
  const std::int64_t end = mono_ns() + ms * 1'000'000LL;
  while (mono_ns() < end) {
    if (s.try_receive(f)) return true;
    (void)s.wait_readable(10);
  }
  return false;
}

void sh(const std::string& cmd) { ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd; }
}  // namespace

TEST(SocketCanHil, MissingInterfaceIsAClearError) {
  sc::SocketCan s;
  sc::SocketCanConfig c;
  c.iface = "nocan7";
  std::string err;
  EXPECT_FALSE(s.open(c, &err));
  EXPECT_NE(err.find("nocan7"), std::string::npos) << err;
}

TEST(SocketCanHil, FiltersPassOnlySubscribedTypesWithKernelTimestamps) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  c.accept_type_ids[0] = 1034;
  c.accept_type_ids[1] = 1011;
  c.n_accept = 2;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  const std::int64_t before = mono_ns();
  ASSERT_EQ(tx.try_send(frame(1030, 5, 1)), sc::TxResult::kSent);  // filtered out
  ASSERT_EQ(tx.try_send(frame(1034, 5, 2)), sc::TxResult::kSent);
  ASSERT_EQ(tx.try_send(frame(1011, 6, 3)), sc::TxResult::kSent);
  dc::CanFrame f;
  ASSERT_TRUE(receive_within(rx, f, 500));
  const std::int64_t after = mono_ns();
  EXPECT_EQ(f.id, frame(1034, 5, 2).id);
  EXPECT_EQ(f.data[0], 2);
  // Kernel receive time, converted to CLOCK_MONOTONIC, lies between send and receive.
  EXPECT_GE(f.stamp_ns, before - 1'000'000);
  EXPECT_LE(f.stamp_ns, after + 1'000'000);
  ASSERT_TRUE(receive_within(rx, f, 500));
  EXPECT_EQ(f.id, frame(1011, 6, 3).id);
  EXPECT_FALSE(receive_within(rx, f, 50));  // the 1030 frame never arrives
  EXPECT_EQ(rx.counters().rx_frames.load(), 2u);
}

TEST(SocketCanHil, SendAndReceiveNeverTouchTheHeap) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  dc::CanFrame f;
  omav::test::HeapGuard g;
  int got = 0;
  for (int i = 0; i < 50; ++i) {
    (void)tx.try_send(frame(1030, 5, static_cast<std::uint8_t>(i)));
    while (rx.try_receive(f)) ++got;
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_GT(got, 0);
}

TEST(SocketCanHil, ReceiveQueueOverflowIsCountedFromTheKernel) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  c.rcvbuf_bytes = 256;  // the kernel raises it to its minimum: a few dozen frames
  ASSERT_TRUE(rx.open(c, &err)) << err;
  for (int i = 0; i < 2000; ++i) (void)tx.try_send(frame(1030, 5, static_cast<std::uint8_t>(i)));
  dc::CanFrame f;
  int got = 0;
  while (receive_within(rx, f, 50)) ++got;
  EXPECT_LT(got, 2000);
  // The kernel reports drops with the next frame queued after them (SO_RXQ_OVFL).
  ASSERT_EQ(tx.try_send(frame(1030, 5, 0xEE)), sc::TxResult::kSent);
  ASSERT_TRUE(receive_within(rx, f, 500));
  EXPECT_EQ(f.data[0], 0xEE);
  EXPECT_EQ(rx.counters().rx_kernel_drops.load() + static_cast<std::uint64_t>(got),
            2000u - tx.counters().tx_dropped_full.load() - tx.counters().tx_errors.load());
}

TEST(SocketCanHil, InterfaceDownIsDetectedAndUpIsRecovered) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  ASSERT_TRUE(tx.link_up());
  sh("ip link set vcan0 down");
  EXPECT_EQ(tx.try_send(frame(1030, 5, 1)), sc::TxResult::kLinkDown);
  EXPECT_FALSE(tx.link_up());
  EXPECT_EQ(tx.try_send(frame(1030, 5, 2)), sc::TxResult::kLinkDown);  // no syscall while down
  EXPECT_EQ(tx.counters().link_down_events.load(), 1u);
  tx.service();  // still down: stays down
  EXPECT_FALSE(tx.link_up());
  sh("ip link set vcan0 up");
  tx.service();
  rx.service();
  EXPECT_TRUE(tx.link_up());
  EXPECT_EQ(tx.counters().reopens.load(), 1u);
  dc::CanFrame f;
  while (rx.try_receive(f)) {
  }
  ASSERT_EQ(tx.try_send(frame(1030, 5, 3)), sc::TxResult::kSent);
  ASSERT_TRUE(receive_within(rx, f, 500));
  EXPECT_EQ(f.data[0], 3);
}

TEST(SocketCanHil, RecreatedInterfaceIsRebound) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  sh("ip link del vcan0 && ip link add dev vcan0 type vcan && ip link set up vcan0");
  (void)tx.try_send(frame(1030, 5, 1));  // old binding: fails or goes nowhere
  tx.service();
  rx.service();
  EXPECT_TRUE(tx.link_up());
  EXPECT_GE(tx.counters().reopens.load() + tx.counters().link_down_events.load(), 1u);
  dc::CanFrame f;
  while (rx.try_receive(f)) {
  }
  ASSERT_EQ(tx.try_send(frame(1030, 5, 9)), sc::TxResult::kSent);
  ASSERT_TRUE(receive_within(rx, f, 500));
  EXPECT_EQ(f.data[0], 9);
}
