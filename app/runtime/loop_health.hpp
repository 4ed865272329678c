#pragma once
// Health of one periodic real-time loop, in fixed storage: cycle and overrun counters plus
// wake-up latency and compute-time histograms. Written by the loop's thread only, read by
// the telemetry thread at any time (relaxed atomics; no locks, no heap).
#include <array>
#include <atomic>
#include <cstdint>

#include "app/runtime/histogram.hpp"

namespace omav::runtime {

struct LoopHealth {
  const char* name{"loop"};
  std::int64_t period_ns{0};
  std::atomic<std::uint64_t> cycles{0};          // bodies executed
  std::atomic<std::uint64_t> overruns{0};        // cycles whose body ended after the next release
  std::atomic<std::uint64_t> missed_periods{0};  // release times skipped after overruns
  std::atomic<std::int64_t> last_compute_ns{0};
  LatencyHistogram wake_latency;                 // actual wake-up − scheduled release
  LatencyHistogram compute;                      // body run time
  // The first kMaxSpikes wake-ups later than spike_threshold_ns (e.g. a frozen virtual CPU),
  // with their release time, for the log. Written by the loop thread only.
  static constexpr int kMaxSpikes = 64;
  std::int64_t spike_threshold_ns{20'000'000};
  std::atomic<std::uint32_t> spikes{0};
  std::array<std::atomic<std::int64_t>, kMaxSpikes> spike_release_ns{};
  std::array<std::atomic<std::int64_t>, kMaxSpikes> spike_latency_ns{};
};

/// Plain copy of a LoopHealth for reporting (non-real-time).
struct LoopHealthSnapshot {
  const char* name{"loop"};
  std::int64_t period_ns{0};
  std::uint64_t cycles{0};
  std::uint64_t overruns{0};
  std::uint64_t missed_periods{0};
  HistogramSnapshot wake_latency;
  HistogramSnapshot compute;
};

inline void snapshot(const LoopHealth& h, LoopHealthSnapshot& out) noexcept {
  out.name = h.name;
  out.period_ns = h.period_ns;
  out.cycles = h.cycles.load(std::memory_order_relaxed);
  out.overruns = h.overruns.load(std::memory_order_relaxed);
  out.missed_periods = h.missed_periods.load(std::memory_order_relaxed);
  h.wake_latency.snapshot(out.wake_latency);
  h.compute.snapshot(out.compute);
}

}  // namespace omav::runtime
