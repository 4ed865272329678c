// Reassembler: each protocol error is detected and counted; good transfers survive errors.
#include <gtest/gtest.h>

#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/dronecan/transfer.hpp"
#include "tests/support/alloc_counter.hpp"

namespace dc = omav::drivers::dronecan;

namespace {
struct Frames {
  dc::CanFrame f[dc::kMaxFramesPerTransfer];
  std::size_t n{0};
};

Frames raw_command(std::uint8_t tid, std::uint8_t node = 10, int escs = 12) {
  dc::RawCommand m;
  m.n = escs;
  for (int i = 0; i < escs; ++i) m.cmd[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(100 * i);
  std::uint8_t buf[dc::kMaxPayloadBytes];
  const std::size_t n = dc::encode(m, buf, sizeof buf);
  Frames fr;
  fr.n = dc::make_frames({&dc::kEscRawCommand, 4, node, tid}, buf, n, 0, fr.f, dc::kMaxFramesPerTransfer);
  return fr;
}

int feed(dc::Reassembler& rx, const Frames& fr, std::int64_t t0 = 0) {
  int done = 0;
  dc::RxTransfer t;
  for (std::size_t i = 0; i < fr.n; ++i) done += rx.accept(fr.f[i], t0 + static_cast<std::int64_t>(i), t) ? 1 : 0;
  return done;
}
}  // namespace

TEST(Reassembler, CompletesConsecutiveTransfersWithoutGaps) {
  dc::Reassembler rx;
  for (std::uint8_t tid = 0; tid < 40; ++tid)
    EXPECT_EQ(feed(rx, raw_command(static_cast<std::uint8_t>(tid & 31)), tid * 1000), 1);
  EXPECT_EQ(rx.counters().transfers, 40u);
  EXPECT_EQ(rx.counters().tid_gaps, 0u);  // 31 -> 0 wraps without a gap
}

TEST(Reassembler, CorruptedPayloadIsACrcError) {
  dc::Reassembler rx;
  Frames fr = raw_command(0);
  fr.f[1].data[3] ^= 0x01;
  EXPECT_EQ(feed(rx, fr), 0);
  EXPECT_EQ(rx.counters().crc_errors, 1u);
  EXPECT_EQ(feed(rx, raw_command(1), 1000), 1);  // recovers on the next transfer
}

TEST(Reassembler, WrongToggleDropsTheTransfer) {
  dc::Reassembler rx;
  Frames fr = raw_command(0);
  fr.f[2].data[fr.f[2].dlc - 1] ^= 0x20;
  EXPECT_EQ(feed(rx, fr), 0);
  EXPECT_EQ(rx.counters().toggle_errors, 1u);
  EXPECT_EQ(rx.counters().missed_start, 1u);  // the last frame then has no transfer
}

TEST(Reassembler, LostFrameIsDetected) {
  dc::Reassembler rx;
  Frames fr = raw_command(0);
  fr.f[1] = fr.f[2];  // frame 1 lost, frame 2 arrives twice: toggle mismatch
  fr.n = 3;
  EXPECT_EQ(feed(rx, fr), 0);
  EXPECT_EQ(rx.counters().toggle_errors, 1u);
}

TEST(Reassembler, TruncatedMiddleFrameIsMalformed) {
  dc::Reassembler rx;
  Frames fr = raw_command(0);
  fr.f[1].data[4] = fr.f[1].data[7];  // keep the tail byte, drop 3 bytes
  fr.f[1].dlc = 5;
  EXPECT_EQ(feed(rx, fr), 0);
  EXPECT_GE(rx.counters().malformed, 1u);
}

TEST(Reassembler, EmptyAndOversizedFramesAreMalformed) {
  dc::Reassembler rx;
  dc::RxTransfer t;
  dc::CanFrame f;
  f.id = raw_command(0).f[0].id;
  f.dlc = 0;
  EXPECT_FALSE(rx.accept(f, 0, t));
  f.dlc = 9;
  EXPECT_FALSE(rx.accept(f, 0, t));
  f.id = 0x20000000u;  // beyond 29 bits
  f.dlc = 1;
  EXPECT_FALSE(rx.accept(f, 0, t));
  EXPECT_EQ(rx.counters().malformed, 3u);
}

TEST(Reassembler, SkippedTransferIdsCountGapsAndRepeatsAreDuplicates) {
  dc::Reassembler rx;
  EXPECT_EQ(feed(rx, raw_command(0), 0), 1);
  EXPECT_EQ(feed(rx, raw_command(0), 10), 0);  // same tid within the timeout
  EXPECT_EQ(rx.counters().duplicates, 1u);
  EXPECT_EQ(feed(rx, raw_command(3), 20), 1);  // 1 and 2 lost
  EXPECT_EQ(rx.counters().tid_gaps, 1u);
}

TEST(Reassembler, StalledTransferTimesOut) {
  dc::Reassembler rx(100);
  Frames fr = raw_command(0);
  dc::RxTransfer t;
  EXPECT_FALSE(rx.accept(fr.f[0], 0, t));
  EXPECT_FALSE(rx.accept(fr.f[1], 1000, t));  // 1000 ns later > 100 ns timeout
  EXPECT_EQ(rx.counters().timeouts, 1u);
  EXPECT_EQ(rx.counters().missed_start, 1u);
}

TEST(Reassembler, InterleavedSourcesAreReassembledSeparately) {
  dc::Reassembler rx;
  Frames a = raw_command(0, 10);
  Frames b = raw_command(0, 11);
  dc::RxTransfer t;
  int done = 0;
  for (std::size_t i = 0; i < a.n; ++i) {
    done += rx.accept(a.f[i], 0, t);
    done += rx.accept(b.f[i], 0, t);
  }
  EXPECT_EQ(done, 2);
  EXPECT_EQ(rx.counters().crc_errors, 0u);
}

TEST(Reassembler, UnknownServiceAndAnonymousFramesAreIgnored) {
  dc::Reassembler rx;
  dc::RxTransfer t;
  dc::CanFrame f;
  f.dlc = 1;
  f.data[0] = 0xC0;
  f.id = (16u << 24) | (1063u << 8) | 5u;  // gnss.Fix2: not subscribed
  EXPECT_FALSE(rx.accept(f, 0, t));
  f.id = (16u << 24) | (1030u << 8) | 0x80u | 5u;  // service frame
  EXPECT_FALSE(rx.accept(f, 0, t));
  f.id = (16u << 24) | (1030u << 8);  // anonymous (node 0)
  EXPECT_FALSE(rx.accept(f, 0, t));
  EXPECT_EQ(rx.counters().unknown_type, 1u);
  EXPECT_EQ(rx.counters().ignored, 2u);
}

TEST(Reassembler, SingleFrameWithToggleSetIsRejected) {
  dc::Reassembler rx;
  dc::RxTransfer t;
  dc::CanFrame f;
  f.id = (16u << 24) | (341u << 8) | 5u;
  f.dlc = 8;
  f.data[7] = 0xE0;  // start, end, toggle=1
  EXPECT_FALSE(rx.accept(f, 0, t));
  EXPECT_EQ(rx.counters().toggle_errors, 1u);
}

TEST(Reassembler, AcceptNeverTouchesTheHeap) {
  dc::Reassembler rx;
  Frames fr = raw_command(0);
  omav::test::HeapGuard g;
  for (int k = 0; k < 100; ++k) {
    for (std::size_t i = 0; i < fr.n; ++i) fr.f[i].data[fr.f[i].dlc - 1] = static_cast<std::uint8_t>((fr.f[i].data[fr.f[i].dlc - 1] & 0xE0) | (k & 31));
    (void)feed(rx, fr, k * 1000);
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(rx.counters().transfers, 100u);
}
