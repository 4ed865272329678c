#pragma once
// The clock injected into the periodic loops, the runtime and the adapters: now (a
// hal::Clock) plus an absolute sleep. MonotonicClock is CLOCK_MONOTONIC; a test can pass
// its own. Real-time safe: noexcept, no heap.
#include <cstdint>

#include "hal/clock.hpp"

namespace omav::runtime {

class RtClock : public hal::Clock {
 public:
  /// Sleep until the clock reads t_ns (absolute). Returns at once if t_ns is past.
  virtual void sleep_until_ns(std::int64_t t_ns) const noexcept = 0;
};

/// CLOCK_MONOTONIC (vDSO read, clock_nanosleep TIMER_ABSTIME).
class MonotonicClock final : public RtClock {
 public:
  std::int64_t now_ns() const noexcept override;
  void sleep_until_ns(std::int64_t t_ns) const noexcept override;
};

/// The process-wide MonotonicClock.
const MonotonicClock& monotonic_clock() noexcept;

}  // namespace omav::runtime
