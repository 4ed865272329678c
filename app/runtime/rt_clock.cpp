#include "app/runtime/rt_clock.hpp"

#include "app/runtime/periodic_loop.hpp"

namespace omav::runtime {

std::int64_t MonotonicClock::now_ns() const noexcept { return monotonic_ns(); }
void MonotonicClock::sleep_until_ns(std::int64_t t_ns) const noexcept { runtime::sleep_until_ns(t_ns); }

const MonotonicClock& monotonic_clock() noexcept {
  static const MonotonicClock clock;
  return clock;
}

}  // namespace omav::runtime
