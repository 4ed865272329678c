#pragma once
// A fixed-period loop on an injected clock (CLOCK_MONOTONIC by default, app/runtime/rt_clock.hpp):
// sleeps (absolute) until each release time, measures wake-up latency (wake − release) and compute time, and counts
// overruns (body still running at the next release). After an overrun the loop skips the
// release times already past (counted as missed) instead of bursting to catch up.
#include <atomic>
#include <cstdint>
#include <ctime>

#include "app/runtime/loop_health.hpp"
#include "app/runtime/rt_clock.hpp"

namespace omav::runtime {

/// CLOCK_MONOTONIC in ns. Real-time safe (vDSO, no syscall on x86-64).
inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

/// Sleep until an absolute CLOCK_MONOTONIC time (retries on EINTR). Real-time safe.
void sleep_until_ns(std::int64_t t_ns) noexcept;

/// What the body of one cycle sees.
struct Tick {
  std::uint64_t index{0};      // 0, 1, 2, ... (missed periods included)
  std::int64_t release_ns{0};  // scheduled release time (CLOCK_MONOTONIC)
  std::int64_t wake_ns{0};     // actual wake-up time
};

class PeriodicLoop {
 public:
  /// health.period_ns must be > 0. The first release is start_ns (or now + one period).
  explicit PeriodicLoop(LoopHealth& health, const RtClock& clock = monotonic_clock()) noexcept
      : h_(health), clock_(clock) {}

  /// Run body(const Tick&) every period until stop becomes true. body must be noexcept.
  /// Real-time safe: no heap, no locks, no formatting.
  template <typename Body>
  void run(const std::atomic<bool>& stop, Body&& body, std::int64_t start_ns = 0) noexcept {
    run(stop, body, start_ns, -1, [](const Tick&) noexcept {});
  }

  /// Two stages per period: body(tick) at each release, then second(tick') at release +
  /// second_offset_ns (0 < offset < period; tick'.release_ns/wake_ns are the second stage's),
  /// sleeping in between. compute = the sum of both bodies' run times; wake-up latency and
  /// spikes are those of the first stage. second_offset_ns < 0: one stage (second unused).
  template <typename Body, typename Second>
  void run(const std::atomic<bool>& stop, Body&& body, std::int64_t start_ns, std::int64_t second_offset_ns,
           Second&& second) noexcept {
    const std::int64_t T = h_.period_ns;
    std::int64_t release = start_ns > 0 ? start_ns : clock_.now_ns() + T;
    std::uint64_t index = 0;
    while (!stop.load(std::memory_order_acquire)) {
      clock_.sleep_until_ns(release);
      const std::int64_t wake = clock_.now_ns();
      h_.wake_latency.record(wake - release);
      if (wake - release > h_.spike_threshold_ns) {
        const std::uint32_t k = h_.spikes.load(std::memory_order_relaxed);
        if (k < static_cast<std::uint32_t>(LoopHealth::kMaxSpikes)) {
          h_.spike_release_ns[k].store(release, std::memory_order_relaxed);
          h_.spike_latency_ns[k].store(wake - release, std::memory_order_relaxed);
        }
        h_.spikes.store(k + 1, std::memory_order_relaxed);
      }
      body(Tick{index, release, wake});
      std::int64_t end = clock_.now_ns();
      std::int64_t busy = end - wake;
      if (second_offset_ns >= 0) {
        const std::int64_t release2 = release + second_offset_ns;
        clock_.sleep_until_ns(release2);
        const std::int64_t wake2 = clock_.now_ns();
        second(Tick{index, release2, wake2});
        end = clock_.now_ns();
        busy += end - wake2;
      }
      h_.compute.record(busy);
      h_.last_compute_ns.store(busy, std::memory_order_relaxed);
      h_.cycles.fetch_add(1, std::memory_order_relaxed);
      std::int64_t next = release + T;
      ++index;
      if (end > next) {
        h_.overruns.fetch_add(1, std::memory_order_relaxed);
        // Skip the releases already in the past; the next one is the first in the future.
        const std::int64_t skipped = (end - next) / T + 1;
        h_.missed_periods.fetch_add(static_cast<std::uint64_t>(skipped), std::memory_order_relaxed);
        next += skipped * T;
        index += static_cast<std::uint64_t>(skipped);
      }
      release = next;
    }
  }

 private:
  LoopHealth& h_;
  const RtClock& clock_;
};

}  // namespace omav::runtime
