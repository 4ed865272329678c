#pragma once
// Fixed-size latency histogram for real-time loops: 1 µs buckets up to 1 ms, then 100 µs
// buckets up to 100 ms, then one overflow bucket; the exact maximum is kept too.
// One writer thread (the loop) records; any thread may snapshot concurrently (relaxed atomic
// counters, so a snapshot may be a few samples behind but is never torn per bucket).
#include <array>
#include <atomic>
#include <cstdint>

namespace omav::runtime {

inline constexpr int kFineBuckets = 1000;     // [k, k+1) µs, k < 1000
inline constexpr int kCoarseBuckets = 990;    // [1 ms + 100 µs·j, +100 µs), up to 100 ms
inline constexpr int kHistBuckets = kFineBuckets + kCoarseBuckets + 1;  // + overflow

/// Bucket index of a duration in ns (negative counts as 0). noexcept, constant time.
constexpr int histogram_bucket(std::int64_t ns) noexcept {
  if (ns < 0) ns = 0;
  const std::int64_t us = ns / 1000;
  if (us < kFineBuckets) return static_cast<int>(us);
  const std::int64_t j = (us - kFineBuckets) / 100;
  if (j < kCoarseBuckets) return kFineBuckets + static_cast<int>(j);
  return kHistBuckets - 1;
}
/// Lower edge of a bucket in µs.
constexpr std::int64_t histogram_bucket_floor_us(int b) noexcept {
  if (b < kFineBuckets) return b;
  return kFineBuckets + static_cast<std::int64_t>(b - kFineBuckets) * 100;
}

/// A plain copy of a histogram, for non-real-time reporting.
struct HistogramSnapshot {
  std::array<std::uint64_t, kHistBuckets> counts{};
  std::uint64_t n{0};
  std::int64_t max_ns{0};

  /// Quantile q in [0,1] as the lower edge (µs) of the bucket holding the ceil(q·n)-th
  /// sample (the same truncation cyclictest's µs histogram uses). 0 if empty.
  double quantile_us(double q) const noexcept;
  double max_us() const noexcept { return static_cast<double>(max_ns) * 1e-3; }
  /// Samples strictly above a threshold (by bucket floor >= threshold).
  std::uint64_t count_at_or_above_us(std::int64_t us) const noexcept;
};

class LatencyHistogram {
 public:
  /// Record one duration. Real-time safe: noexcept, no heap, no locks; single writer.
  void record(std::int64_t ns) noexcept {
    auto& c = counts_[static_cast<std::size_t>(histogram_bucket(ns))];
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (ns > max_ns_.load(std::memory_order_relaxed)) max_ns_.store(ns, std::memory_order_relaxed);
    n_.store(n_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  /// Copy out (any thread). noexcept, no heap.
  void snapshot(HistogramSnapshot& out) const noexcept;
  /// Forget everything (only while the writer is not running).
  void clear() noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, kHistBuckets> counts_{};
  std::atomic<std::uint64_t> n_{0};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace omav::runtime
