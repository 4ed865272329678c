#include "app/runtime/histogram.hpp"

#include <cmath>

namespace omav::runtime {

double HistogramSnapshot::quantile_us(double q) const noexcept {
  if (n == 0) return 0.0;
  if (q < 0.0) q = 0.0;
  if (q > 1.0) q = 1.0;
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  if (rank == 0) rank = 1;
  std::uint64_t cum = 0;
  for (int b = 0; b < kHistBuckets; ++b) {
    cum += counts[static_cast<std::size_t>(b)];
    if (cum >= rank) {
      if (b == kHistBuckets - 1) return max_us();  // overflow bucket: the exact max
      return static_cast<double>(histogram_bucket_floor_us(b));
    }
  }
  return max_us();
}

std::uint64_t HistogramSnapshot::count_at_or_above_us(std::int64_t us) const noexcept {
  std::uint64_t c = 0;
  for (int b = 0; b < kHistBuckets; ++b)
    if (histogram_bucket_floor_us(b) >= us) c += counts[static_cast<std::size_t>(b)];
  return c;
}

void LatencyHistogram::snapshot(HistogramSnapshot& out) const noexcept {
  std::uint64_t n = 0;
  for (std::size_t b = 0; b < counts_.size(); ++b) {
    out.counts[b] = counts_[b].load(std::memory_order_relaxed);
    n += out.counts[b];
  }
  out.n = n;  // consistent with the bucket counts read
  out.max_ns = max_ns_.load(std::memory_order_relaxed);
}

void LatencyHistogram::clear() noexcept {
  for (auto& c : counts_) c.store(0, std::memory_order_relaxed);
  n_.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
}

}  // namespace omav::runtime
