#include "app/runtime/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace omav::runtime {
namespace {

TEST(PeriodicLoop, ReleasesAreExactlyOnePeriodApartAndLatencyIsMeasured) {
  LoopHealth h;
  h.period_ns = 2'000'000;  // 2 ms
  PeriodicLoop loop(h);
  std::atomic<bool> stop{false};
  std::vector<Tick> ticks;
  ticks.reserve(100);
  loop.run(stop, [&](const Tick& t) noexcept {
    ticks.push_back(t);
    if (ticks.size() == 50) stop.store(true);
  });
  ASSERT_EQ(ticks.size(), 50u);
  std::uint64_t overruns = h.overruns.load();
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    const auto steps = ticks[i].index - ticks[i - 1].index;  // >1 only after an overrun
    EXPECT_EQ(ticks[i].release_ns - ticks[i - 1].release_ns,
              static_cast<std::int64_t>(steps) * h.period_ns);
    EXPECT_GE(ticks[i].wake_ns, ticks[i].release_ns);  // TIMER_ABSTIME never wakes early
  }
  EXPECT_EQ(h.cycles.load(), 50u);
  HistogramSnapshot lat;
  h.wake_latency.snapshot(lat);
  EXPECT_EQ(lat.n, 50u);
  EXPECT_GE(h.missed_periods.load(), overruns);
}

// A body that runs 2.5 periods every 5th cycle overruns; the loop skips the releases already
// past (counted as missed) and stays on the original grid. The machine is shared, so extra
// overruns from scheduling hiccups may occur; the bookkeeping must account for every one.
TEST(PeriodicLoop, OverrunsAreCountedAndPastReleasesSkipped) {
  LoopHealth h;
  h.period_ns = 4'000'000;  // 4 ms
  PeriodicLoop loop(h);
  std::atomic<bool> stop{false};
  std::vector<Tick> ticks;
  std::vector<std::int64_t> ends;
  ticks.reserve(64);
  ends.reserve(64);
  loop.run(stop, [&](const Tick& t) noexcept {
    ticks.push_back(t);
    if (ticks.size() % 5 == 0) {
      while (monotonic_ns() < t.release_ns + 5 * h.period_ns / 2) {
      }
    }
    if (ticks.size() == 21) stop.store(true);
    ends.push_back(monotonic_ns());
  });
  ASSERT_EQ(ticks.size(), 21u);
  const std::int64_t T = h.period_ns;
  const std::int64_t t0 = ticks.front().release_ns;
  std::uint64_t overruns = 0, missed = 0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    EXPECT_EQ(ticks[i].release_ns - t0, static_cast<std::int64_t>(ticks[i].index) * T);
    if (i + 1 == ticks.size()) break;
    const std::uint64_t gap = ticks[i + 1].index - ticks[i].index;
    if (gap > 1) {
      ++overruns;
      missed += gap - 1;
      // The next release is after the body ended (the past ones were skipped).
      EXPECT_GT(ticks[i + 1].release_ns, ends[i]);
    }
    if ((i + 1) % 5 == 0) { EXPECT_GE(gap, 3u) << "deliberate 2.5-period overrun at tick " << i; }
  }
  // The last tick (index 20, not a busy one) may itself have overrun only by a hiccup.
  EXPECT_GE(h.overruns.load(), overruns);
  EXPECT_LE(h.overruns.load(), overruns + 1);
  EXPECT_GE(overruns, 4u);
  EXPECT_GE(h.missed_periods.load(), missed);
  EXPECT_GE(missed, 8u);  // (2.5T − T)/T + 1 = 2 per deliberate overrun
}

}  // namespace
}  // namespace omav::runtime

namespace omav::runtime {
namespace {

// Late wake-ups beyond the threshold are kept with their release times (first kMaxSpikes).
TEST(PeriodicLoop, LateWakeUpsAreRecordedAsSpikes) {
  LoopHealth h;
  h.period_ns = 1'000'000;
  h.spike_threshold_ns = -1;  // every wake-up counts: all releases must be recorded in order
  PeriodicLoop loop(h);
  std::atomic<bool> stop{false};
  std::vector<Tick> ticks;
  ticks.reserve(16);
  loop.run(stop, [&](const Tick& t) noexcept {
    ticks.push_back(t);
    if (ticks.size() == 10) stop.store(true);
  });
  ASSERT_EQ(h.spikes.load(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(h.spike_release_ns[i].load(), ticks[i].release_ns);
    EXPECT_EQ(h.spike_latency_ns[i].load(), ticks[i].wake_ns - ticks[i].release_ns);
  }
  LoopHealth quiet;
  quiet.period_ns = 1'000'000;
  quiet.spike_threshold_ns = 1'000'000'000;  // 1 s: never
  PeriodicLoop loop2(quiet);
  std::atomic<bool> stop2{false};
  int n = 0;
  loop2.run(stop2, [&](const Tick&) noexcept {
    if (++n == 10) stop2.store(true);
  });
  EXPECT_EQ(quiet.spikes.load(), 0u);
}


// Two stages per period (omav_fc's allocation thread: observe, then output after the NMPC's
// feedback): the second runs at release + offset of the same period, never before it, after
// the first; compute time counts both bodies but not the sleep between them.
TEST(PeriodicLoop, TheSecondStageRunsAtItsOffsetInTheSamePeriodAndItsSleepIsNotCompute) {
  LoopHealth h;
  h.period_ns = 4'000'000;  // 4 ms
  PeriodicLoop loop(h);
  std::atomic<bool> stop{false};
  std::vector<Tick> first, second;
  first.reserve(40);
  second.reserve(40);
  const std::int64_t offset = 1'500'000;
  loop.run(
      stop, [&](const Tick& t) noexcept { first.push_back(t); }, 0, offset,
      [&](const Tick& t) noexcept {
        second.push_back(t);
        if (second.size() == 30) stop.store(true);
      });
  ASSERT_EQ(first.size(), 30u);
  ASSERT_EQ(second.size(), 30u);
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(second[i].index, first[i].index);
    EXPECT_EQ(second[i].release_ns, first[i].release_ns + offset);
    EXPECT_GE(second[i].wake_ns, second[i].release_ns);
    EXPECT_GE(second[i].wake_ns, first[i].wake_ns);
  }
  HistogramSnapshot c;
  h.compute.snapshot(c);
  EXPECT_EQ(c.n, 30u);
  // Both bodies are trivial: the median compute time is far below the 1.5 ms sleep between them.
  EXPECT_LT(c.quantile_us(0.5), 500.0);
}

}  // namespace
}  // namespace omav::runtime
