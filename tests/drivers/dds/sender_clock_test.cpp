// SenderClockMap (drivers/dds/sender_clock.hpp): the least-delayed sample's offset, one bad
// stamp ignored, a clock jump re-seated after `confirm` samples, the fixed mode.
#include <gtest/gtest.h>

#include "drivers/dds/sender_clock.hpp"

namespace omav::dds {
namespace {

constexpr std::int64_t kMs = 1'000'000, kS = 1'000'000'000;
constexpr std::int64_t kAhead = 1000 * kS;  // the sender's clock reads 1000 s more than ours

TEST(SenderClock, OffsetIsTheLeastDelayedSamples) {
  SenderClockMap m;
  EXPECT_FALSE(m.ready());
  // Sent at local times 0, 10, 20, 30 ms with transport delays 5, 1, 3, 2 ms.
  const std::int64_t sent[] = {0, 10 * kMs, 20 * kMs, 30 * kMs}, delay[] = {5 * kMs, 1 * kMs, 3 * kMs, 2 * kMs};
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(m.observe(sent[i] + kAhead, sent[i] + delay[i]));
  ASSERT_TRUE(m.ready());
  // candidate = receive − sender = delay − 1000 s; the minimum is 1 ms − 1000 s.
  EXPECT_EQ(m.offset_ns(), 1 * kMs - kAhead);
  EXPECT_EQ(m.to_local(40 * kMs + kAhead), 41 * kMs);  // late by the least delay, 1 ms
}

TEST(SenderClock, OneBadStampDoesNotMoveTheMapping) {
  SenderClockMap m;
  m.observe(kAhead, 1 * kMs);
  const std::int64_t before = m.offset_ns();
  EXPECT_FALSE(m.observe(kAhead - 5 * kS, 20 * kMs));  // a stamp 5 s old
  EXPECT_EQ(m.offset_ns(), before);
  EXPECT_FALSE(m.observe(kAhead + 5 * kS, 30 * kMs));  // then one 5 s ahead: not agreeing
  EXPECT_EQ(m.offset_ns(), before);
  EXPECT_TRUE(m.observe(kAhead + 40 * kMs, 41 * kMs));  // genuine again
  EXPECT_EQ(m.resyncs(), 0u);
  // The bad one maps to 5 s in the past, so the consumer's age check refuses it.
  EXPECT_EQ(m.to_local(kAhead - 5 * kS), 1 * kMs - 5 * kS);
}

TEST(SenderClock, AJumpOfTheSenderClockIsReseatedAfterConfirmSamples) {
  SenderClockMap m;  // confirm = 3
  m.observe(kAhead, 1 * kMs);
  const std::int64_t jumped = kAhead + 10 * kS;  // the sender's wall clock stepped by 10 s
  EXPECT_FALSE(m.observe(jumped + 10 * kMs, 11 * kMs));
  EXPECT_FALSE(m.observe(jumped + 20 * kMs, 21 * kMs));
  EXPECT_TRUE(m.observe(jumped + 30 * kMs, 31 * kMs));
  EXPECT_EQ(m.resyncs(), 1u);
  EXPECT_EQ(m.offset_ns(), 1 * kMs - jumped);
}

TEST(SenderClock, FixedOffsetWhenNotEstimating) {
  SenderClockParams p;
  p.estimate = false;
  p.fixed_offset_ns = 0;  // a sender on this host's monotonic clock
  SenderClockMap m(p);
  EXPECT_TRUE(m.ready());
  EXPECT_FALSE(m.observe(5 * kS, 7 * kS));
  EXPECT_EQ(m.to_local(5 * kS), 5 * kS);
}

TEST(SenderClock, ExtremeStampsDoNotOverflow) {
  SenderClockMap m;
  EXPECT_FALSE(m.observe(INT64_MIN, INT64_MAX));  // the candidate overflows: unused
  EXPECT_FALSE(m.ready());
  m.observe(0, -kS);
  EXPECT_EQ(m.to_local(INT64_MIN), INT64_MIN);
}

}  // namespace
}  // namespace omav::dds
