#include "app/runtime/histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace omav::runtime {
namespace {

TEST(Histogram, BucketsAreOneMicrosecondUpToAMillisecondThenHundred) {
  EXPECT_EQ(histogram_bucket(-5), 0);
  EXPECT_EQ(histogram_bucket(999), 0);
  EXPECT_EQ(histogram_bucket(1000), 1);
  EXPECT_EQ(histogram_bucket(999999), 999);
  EXPECT_EQ(histogram_bucket(1000000), 1000);
  EXPECT_EQ(histogram_bucket(1099999), 1000);
  EXPECT_EQ(histogram_bucket(1100000), 1001);
  EXPECT_EQ(histogram_bucket(99999999), kHistBuckets - 2);
  EXPECT_EQ(histogram_bucket(100000000), kHistBuckets - 1);
  EXPECT_EQ(histogram_bucket_floor_us(1001), 1100);
}

// Quantiles from the buckets equal the exact order statistic truncated to the bucket floor.
TEST(Histogram, QuantilesMatchSortedSamplesTruncatedToTheBucket) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(std::log(50e3), 0.6);  // ~50 µs median, long tail
  std::vector<std::int64_t> xs;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const auto ns = static_cast<std::int64_t>(dist(rng));
    xs.push_back(ns);
    h.record(ns);
  }
  std::sort(xs.begin(), xs.end());
  HistogramSnapshot s;
  h.snapshot(s);
  ASSERT_EQ(s.n, xs.size());
  EXPECT_EQ(s.max_ns, xs.back());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(xs.size())));
    const std::int64_t exact = xs[rank - 1];
    const double expect = static_cast<double>(histogram_bucket_floor_us(histogram_bucket(exact)));
    EXPECT_DOUBLE_EQ(s.quantile_us(q), expect) << "q=" << q;
  }
}

TEST(Histogram, OverflowQuantileReportsTheExactMaximum) {
  LatencyHistogram h;
  h.record(10'000);
  h.record(250'000'000);  // 250 ms, beyond the last coarse bucket
  HistogramSnapshot s;
  h.snapshot(s);
  EXPECT_DOUBLE_EQ(s.quantile_us(1.0), 250000.0);
  EXPECT_DOUBLE_EQ(s.quantile_us(0.5), 10.0);
  EXPECT_EQ(s.count_at_or_above_us(1000), 1u);
}

TEST(Histogram, EmptyHistogramReportsZero) {
  LatencyHistogram h;
  HistogramSnapshot s;
  h.snapshot(s);
  EXPECT_EQ(s.n, 0u);
  EXPECT_DOUBLE_EQ(s.quantile_us(0.99), 0.0);
}

TEST(Histogram, RecordAndSnapshotDoNotAllocate) {
  LatencyHistogram h;
  HistogramSnapshot s;
  test::HeapGuard g;
  for (int i = 0; i < 1000; ++i) h.record(i * 1000);
  h.snapshot(s);
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(s.n, 1000u);
}

}  // namespace
}  // namespace omav::runtime
