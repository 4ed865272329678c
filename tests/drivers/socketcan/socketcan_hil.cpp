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

// The CAN HAL shares one socket between the 200 Hz sender and its receive thread: telemetry
// from another node must all arrive while the HAL is sending.
#include <thread>

#include "drivers/can_hal/can_hal.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/transfer.hpp"

namespace {
struct MonoClock : omav::hal::Clock {
  std::int64_t now_ns() const noexcept override { return mono_ns(); }
};
}  // namespace

TEST(SocketCanHil, CanHalReceivesTelemetryWhileSending) {
  namespace ch = omav::drivers::can_hal;
  ch::CanActuatorParams p;
  p.iface = kIf;
  p.n_rotors = 12;
  p.n_esc_slots = 12;
  for (int r = 0; r < 12; ++r) {
    p.esc_index[static_cast<std::size_t>(r)] = r;
    p.direction[static_cast<std::size_t>(r)] = 1;
  }
  p.n_servos = 6;
  for (int u = 0; u < 6; ++u) {
    p.actuator_id[static_cast<std::size_t>(u)] = u;
    p.servo_sign[static_cast<std::size_t>(u)] = 1;
  }
  p.telemetry_required = false;
  MonoClock clk;
  ch::CanHal hal;
  std::string err;
  ASSERT_TRUE(hal.open(p, 0, clk, &err)) << err;
  sc::SocketCan esc;
  sc::SocketCanConfig c;
  c.iface = kIf;
  ASSERT_TRUE(esc.open(c, &err)) << err;
  omav::hal::ActuatorCommand cmd;
  cmd.armed = true;
  cmd.n_rotors = 12;
  cmd.n_units = 6;
  dc::TransferIdCounter tid;
  constexpr int kN = 60;
  for (int i = 0; i < kN; ++i) {
    (void)hal.output().write(cmd);
    dc::EscStatus s;
    s.esc_index = static_cast<std::uint8_t>(i % 12);
    s.rpm = 1000 + i;
    std::uint8_t buf[dc::kMaxPayloadBytes];
    dc::CanFrame fr[dc::kMaxFramesPerTransfer];
    const std::size_t k = dc::make_frames({&dc::kEscStatus, 16, 33, tid.next()}, buf, dc::encode(s, buf, sizeof buf),
                                          0, fr, dc::kMaxFramesPerTransfer);
    for (std::size_t j = 0; j < k; ++j) ASSERT_EQ(esc.try_send(fr[j]), sc::TxResult::kSent);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::int64_t end = mono_ns() + 2'000'000'000;
  while (hal.rx().transfers < static_cast<std::uint64_t>(kN) && mono_ns() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // Every transfer arrives, except one whose frames were split by a host-side stall of the
  // UML guest longer than the 100 ms transfer timeout: each such loss must be a counted timeout.
  const auto snap = hal.rx();
  EXPECT_EQ(snap.transfers + snap.timeouts, static_cast<std::uint64_t>(kN))
      << "frames=" << snap.frames << " crc=" << snap.crc_errors << " toggle=" << snap.toggle_errors
      << " malformed=" << snap.malformed << " missed_start=" << snap.missed_start << " gaps=" << snap.tid_gaps
      << " timeouts=" << snap.timeouts
      << " sock_rx=" << hal.socket().counters().rx_frames.load() << " kernel_drops=" << hal.socket().counters().rx_kernel_drops.load();
  EXPECT_EQ(hal.rx().crc_errors, 0u);
  EXPECT_LE(snap.timeouts, 2u);
  EXPECT_EQ(hal.telemetry().esc((kN - 1) % 12).rpm, 1000 + kN - 1);
  hal.close();
}

// Interface down and back up while the CAN HAL writes at 200 Hz: writes report kBusError
// while down (nothing blocks), and the receive thread's link service restores kOk after up.
TEST(SocketCanHil, CanHalWritesRecoverAfterLinkDownUp) {
  namespace ch = omav::drivers::can_hal;
  ch::CanActuatorParams p;
  p.iface = kIf;
  p.n_rotors = 12;
  p.n_esc_slots = 12;
  for (int r = 0; r < 12; ++r) {
    p.esc_index[static_cast<std::size_t>(r)] = r;
    p.direction[static_cast<std::size_t>(r)] = 1;
  }
  p.n_servos = 6;
  for (int u = 0; u < 6; ++u) {
    p.actuator_id[static_cast<std::size_t>(u)] = u;
    p.servo_sign[static_cast<std::size_t>(u)] = 1;
  }
  p.telemetry_required = false;
  MonoClock clk;
  ch::CanHal hal;
  std::string err;
  ASSERT_TRUE(hal.open(p, 0, clk, &err)) << err;
  omav::hal::ActuatorCommand cmd;
  cmd.armed = true;
  cmd.n_rotors = 12;
  cmd.n_units = 6;
  int ok_before = 0, bus_while_down = 0, writes_down = 0;
  for (int i = 0; i < 40; ++i) {
    ok_before += hal.output().write(cmd) == omav::hal::OutputStatus::kOk;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  sh("ip link set vcan0 down");
  for (int i = 0; i < 40; ++i) {
    const std::int64_t t = mono_ns();
    bus_while_down += hal.output().write(cmd) == omav::hal::OutputStatus::kBusError;
    // Never waits on the socket; the bound only allows for host-side stalls of the UML guest
    // (150 ms observed), a blocking send on a down link would hang far longer.
    EXPECT_LT(mono_ns() - t, 500'000'000);
    ++writes_down;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  sh("ip link set vcan0 up");
  const std::int64_t up_at = mono_ns();
  std::int64_t recovered_after_ns = -1;
  while (mono_ns() - up_at < 2'000'000'000) {
    if (hal.output().write(cmd) == omav::hal::OutputStatus::kOk) {
      recovered_after_ns = mono_ns() - up_at;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(ok_before, 40);
  EXPECT_EQ(bus_while_down, writes_down);
  ASSERT_GE(recovered_after_ns, 0) << "no recovery within 2 s";
  std::printf("link up -> first kOk write: %.1f ms; link_down_events=%llu reopens=%llu\n",
              static_cast<double>(recovered_after_ns) * 1e-6,
              static_cast<unsigned long long>(hal.socket().counters().link_down_events.load()),
              static_cast<unsigned long long>(hal.socket().counters().reopens.load()));
  EXPECT_GE(hal.socket().counters().link_down_events.load(), 1u);
  hal.close();
}
