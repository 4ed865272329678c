// The run log's lock-free ring: order and wrap-around, a full ring refuses and counts,
// push/pop never allocate, and one producer thread against one consumer thread loses and
// reorders nothing.
#include "app/telemetry/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "app/telemetry/log_ring.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::telemetry {
namespace {

TEST(SpscRing, KeepsOrderAcrossManyWrapArounds) {
  SpscRing<int> r(3);
  int next_in = 0, next_out = 0, v = -1;
  for (int round = 0; round < 100; ++round) {  // 1 or 2 in, then all out: indices wrap
    const int n = 1 + round % 3;
    for (int i = 0; i < n; ++i) ASSERT_TRUE(r.push(next_in++));
    while (r.pop(v)) EXPECT_EQ(v, next_out++);
  }
  EXPECT_EQ(next_out, next_in);
  EXPECT_EQ(r.pushed(), static_cast<std::uint64_t>(next_in));
  EXPECT_EQ(r.dropped(), 0u);
  EXPECT_EQ(r.high_water(), 3u);
}

TEST(SpscRing, AFullRingRefusesTheNewestAndCountsIt) {
  SpscRing<int> r(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_FALSE(r.push(4));
  EXPECT_FALSE(r.push(5));
  EXPECT_EQ(r.dropped(), 2u);
  EXPECT_EQ(r.pushed(), 4u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {  // the oldest four, unchanged
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.pop(v));
  EXPECT_TRUE(r.push(6));  // room again
  ASSERT_TRUE(r.pop(v));
  EXPECT_EQ(v, 6);
  EXPECT_EQ(r.dropped(), 2u);
}

TEST(SpscRing, PushAndPopOfLogSamplesAllocateNothing) {
  LogRing r(log_ring_rows(200.0));
  EXPECT_EQ(r.capacity(), 400u);  // 2 s at 200 Hz
  flight::LogSample s, out;
  test::HeapGuard heap;
  for (int i = 0; i < 1000; ++i) {  // 2.5 laps, with the ring full for a while
    s.t_s = i * 0.005;
    r.push(s);
    if (i % 2 == 0) r.pop(out);
  }
  while (r.pop(out)) {
  }
  EXPECT_EQ(heap.count(), 0u);
  EXPECT_EQ(r.pushed() + r.dropped(), 1000u);
  EXPECT_GT(r.dropped(), 0u);
}

TEST(SpscRing, OneProducerOneConsumerThreadLoseNothing) {
  constexpr std::uint64_t kN = 200000;
  SpscRing<std::uint64_t> r(64);
  std::uint64_t got = 0, bad = 0;
  std::thread consumer([&] {
    std::uint64_t v = 0;
    while (got < kN)
      if (r.pop(v)) bad += (v != got++);
  });
  for (std::uint64_t i = 0; i < kN; ++i)
    while (!r.push(i)) std::this_thread::yield();  // full: retry (the test's choice, not the RT side's)
  consumer.join();
  EXPECT_EQ(got, kN);
  EXPECT_EQ(bad, 0u);
}

}  // namespace
}  // namespace omav::telemetry
