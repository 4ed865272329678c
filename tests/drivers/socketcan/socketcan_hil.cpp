// SocketCAN driver on a real kernel CAN stack (run inside tools/vcan-run: needs vcan0 and
// root for `ip link`). Not a *_test.cpp on purpose: it cannot run without vcan, so ctest runs
// it only through tools/vcan-run (tests.cmake).
#include <gtest/gtest.h>
#include <time.h>

#include <linux/can.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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

// ---- batched paths (sendmmsg / recvmmsg) -----------------------------------------------------
namespace {
// Drain rx with try_receive_batch until `want` frames arrived or ms passed.
std::size_t receive_batches(sc::SocketCan& rx, std::vector<dc::CanFrame>& got, std::size_t want, int ms,
                            std::size_t* calls_with_frames = nullptr) {
  const std::int64_t end = mono_ns() + ms * 1'000'000LL;
  dc::CanFrame buf[sc::SocketCan::kMaxBatch];
  while (got.size() < want && mono_ns() < end) {
    const std::size_t n = rx.try_receive_batch(buf, sc::SocketCan::kMaxBatch);
    if (n == 0) {
      (void)rx.wait_readable(10);
      continue;
    }
    if (calls_with_frames != nullptr) ++*calls_with_frames;
    for (std::size_t i = 0; i < n; ++i) got.push_back(buf[i]);
  }
  return got.size();
}
}  // namespace

TEST(SocketCanHil, SendBatchQueuesEveryFrameInOrderAcrossChunks) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  c.sndbuf_bytes = 1 << 20;  // room for the whole batch (capped by net.core.wmem_max)
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  c.rcvbuf_bytes = 1 << 20;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  constexpr std::size_t kN = 2 * sc::SocketCan::kMaxBatch + 22;  // three sendmmsg chunks
  std::vector<dc::CanFrame> out(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    out[i] = frame(1030, 5, static_cast<std::uint8_t>(i));
    out[i].data[1] = static_cast<std::uint8_t>(i >> 8);
    out[i].dlc = 2;
  }
  const std::int64_t before = mono_ns();
  sc::TxResult why = sc::TxResult::kError;
  const std::size_t sent = tx.try_send_batch(out.data(), kN, &why);
  const auto& tc = tx.counters();
  // Every frame offered lands in exactly one counter; what was queued is a prefix.
  EXPECT_EQ(tc.tx_frames.load() + tc.tx_dropped_full.load() + tc.tx_dropped_down.load() + tc.tx_errors.load(), kN);
  EXPECT_EQ(tc.tx_frames.load(), sent);
  EXPECT_EQ(sent, kN) << "refusal " << static_cast<int>(why) << " dropped_full " << tc.tx_dropped_full.load();
  EXPECT_EQ(why, sc::TxResult::kSent);
  std::vector<dc::CanFrame> got;
  std::size_t calls = 0;
  receive_batches(rx, got, sent, 2000, &calls);
  const std::int64_t after = mono_ns();
  ASSERT_EQ(got.size(), sent);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].id, out[i].id);
    EXPECT_EQ(got[i].dlc, 2);
    EXPECT_EQ(got[i].data[0], out[i].data[0]) << "frame " << i << " out of order";
    EXPECT_EQ(got[i].data[1], out[i].data[1]) << "frame " << i << " out of order";
    EXPECT_GE(got[i].stamp_ns, before - 1'000'000);
    EXPECT_LE(got[i].stamp_ns, after + 1'000'000);
    if (i > 0) { EXPECT_GE(got[i].stamp_ns, got[i - 1].stamp_ns); }
  }
  // Batched receive: far fewer calls than frames (kMaxBatch per call at most).
  EXPECT_GE(calls, (kN + sc::SocketCan::kMaxBatch - 1) / sc::SocketCan::kMaxBatch);
  EXPECT_LT(calls, kN / 4);
  EXPECT_EQ(rx.counters().rx_frames.load(), kN);
}

TEST(SocketCanHil, SendBatchOnADownLinkCountsEveryFrameAndNeverBlocks) {
  sc::SocketCan tx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  dc::CanFrame out[10];
  for (int i = 0; i < 10; ++i) out[i] = frame(1030, 5, static_cast<std::uint8_t>(i));
  sh("ip link set vcan0 down");
  sc::TxResult why = sc::TxResult::kSent;
  EXPECT_EQ(tx.try_send_batch(out, 10, &why), 0u);  // the kernel says ENETDOWN
  EXPECT_EQ(why, sc::TxResult::kLinkDown);
  EXPECT_FALSE(tx.link_up());
  EXPECT_EQ(tx.try_send_batch(out, 7, &why), 0u);  // known down: no syscall
  EXPECT_EQ(why, sc::TxResult::kLinkDown);
  EXPECT_EQ(tx.counters().tx_dropped_down.load(), 17u);
  EXPECT_EQ(tx.counters().tx_frames.load(), 0u);
  EXPECT_EQ(tx.counters().link_down_events.load(), 1u);
  sh("ip link set vcan0 up");
  tx.service();
  ASSERT_TRUE(tx.link_up());
  EXPECT_EQ(tx.try_send_batch(out, 10, &why), 10u);
  EXPECT_EQ(why, sc::TxResult::kSent);
  EXPECT_EQ(tx.counters().tx_frames.load(), 10u);
}

TEST(SocketCanHil, ReceiveBatchSkipsAndCountsStandardFramesAndHonoursFilters) {
  sc::SocketCan rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  c.accept_type_ids[0] = 1034;
  c.n_accept = 1;
  std::string err;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  // A plain raw socket sends what our driver never would: 11-bit and RTR frames.
  const int raw = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(raw, 0);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, kIf, IFNAMSIZ - 1);
  ASSERT_EQ(::ioctl(raw, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = ifr.ifr_ifindex;
  ASSERT_EQ(::bind(raw, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  auto put = [&](canid_t id, std::uint8_t b) {
    can_frame cf{};
    cf.can_id = id;
    cf.can_dlc = 1;
    cf.data[0] = b;
    ASSERT_EQ(::write(raw, &cf, sizeof cf), static_cast<ssize_t>(sizeof cf));
  };
  const canid_t esc_status = CAN_EFF_FLAG | (16u << 24) | (1034u << 8) | 7u;
  put(esc_status, 1);
  put(0x123, 2);                                              // 11-bit: passes no filter
  put(esc_status | CAN_RTR_FLAG, 3);                          // RTR: filtered by the kernel
  put(CAN_EFF_FLAG | (16u << 24) | (1030u << 8) | 7u, 4);     // other type: filtered
  put(esc_status, 5);
  ::close(raw);
  std::vector<dc::CanFrame> got;
  receive_batches(rx, got, 2, 1000);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].data[0], 1);
  EXPECT_EQ(got[1].data[0], 5);
  EXPECT_EQ(got[0].id, esc_status & CAN_EFF_MASK);
  dc::CanFrame buf[4];
  EXPECT_EQ(rx.try_receive_batch(buf, 4), 0u);  // nothing else queued
  EXPECT_EQ(rx.counters().rx_frames.load(), 2u);

  // Unfiltered, the 11-bit frame reaches the socket and is counted, not returned.
  sc::SocketCan all;
  c.n_accept = 0;
  ASSERT_TRUE(all.open(c, &err)) << err;
  sc::SocketCan tx;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  const int raw2 = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(raw2, 0);
  ASSERT_EQ(::bind(raw2, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  can_frame std_frame{};
  std_frame.can_id = 0x321;
  std_frame.can_dlc = 0;
  ASSERT_EQ(::write(raw2, &std_frame, sizeof std_frame), static_cast<ssize_t>(sizeof std_frame));
  ::close(raw2);
  ASSERT_EQ(tx.try_send(frame(1030, 5, 9)), sc::TxResult::kSent);
  got.clear();
  receive_batches(all, got, 1, 1000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data[0], 9);
  EXPECT_EQ(all.counters().rx_non_extended.load(), 1u);
}

TEST(SocketCanHil, ReceiveBatchCountsKernelDrops) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  c.rcvbuf_bytes = 256;  // the kernel raises it to its minimum: a few dozen frames
  ASSERT_TRUE(rx.open(c, &err)) << err;
  dc::CanFrame out[sc::SocketCan::kMaxBatch];
  for (std::size_t i = 0; i < sc::SocketCan::kMaxBatch; ++i) out[i] = frame(1030, 5, static_cast<std::uint8_t>(i));
  std::size_t offered = 0;
  for (int k = 0; k < 30; ++k) {
    (void)tx.try_send_batch(out, sc::SocketCan::kMaxBatch, nullptr);
    offered += sc::SocketCan::kMaxBatch;
  }
  std::vector<dc::CanFrame> got;
  receive_batches(rx, got, offered, 300);
  EXPECT_LT(got.size(), offered);
  dc::CanFrame last = frame(1030, 5, 0xEE);
  ASSERT_EQ(tx.try_send_batch(&last, 1, nullptr), 1u);
  const std::size_t before = got.size();
  receive_batches(rx, got, before + 1, 500);
  ASSERT_EQ(got.size(), before + 1);
  EXPECT_EQ(got.back().data[0], 0xEE);
  EXPECT_EQ(rx.counters().rx_kernel_drops.load() + got.size(),
            offered + 1 - tx.counters().tx_dropped_full.load() - tx.counters().tx_errors.load());
}

TEST(SocketCanHil, BatchedSendAndReceiveNeverTouchTheHeap) {
  sc::SocketCan tx, rx;
  sc::SocketCanConfig c;
  c.iface = kIf;
  std::string err;
  ASSERT_TRUE(tx.open(c, &err)) << err;
  ASSERT_TRUE(rx.open(c, &err)) << err;
  dc::CanFrame out[8], in[sc::SocketCan::kMaxBatch];
  for (int i = 0; i < 8; ++i) out[i] = frame(1030, 5, static_cast<std::uint8_t>(i));
  std::size_t got = 0;
  omav::test::HeapGuard g;
  for (int i = 0; i < 50; ++i) {
    (void)tx.try_send_batch(out, 8, nullptr);
    got += rx.try_receive_batch(in, sc::SocketCan::kMaxBatch);
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_GT(got, 0u);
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
