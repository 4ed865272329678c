#pragma once
// omav's three time bases and the one place that converts between them.
//   monotonic  CLOCK_MONOTONIC ns: kernel receive stamps, the UDP state sender on this
//              machine, the CAN HAL's own clock.
//   runtime    ns since the runtime's t = 0: omav_fc's common loop start, omav_sim's plant
//              time 0. Every stamp that enters the flight step (state samples, commands,
//              its `now`) is runtime time.
//   flight     s since take-off: controllers, references, wrench trajectories, log.csv t_s.
// The conversions saturate instead of overflowing (a sample stamped INT64_MIN stays far in
// the past, never wraps into the future). Plain functions, noexcept, no OS calls.
#include <cstdint>
#include <limits>

#include "hal/clock.hpp"

namespace omav::hal {

/// a − b without signed overflow (saturates at the int64 range).
inline std::int64_t saturating_sub(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  if (__builtin_sub_overflow(a, b, &r))
    return b < 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return r;
}
/// a + b without signed overflow (saturates at the int64 range).
inline std::int64_t saturating_add(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r))
    return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return r;
}

/// Where the runtime's t = 0 lies on CLOCK_MONOTONIC. Set once before the real-time loops
/// start (omav_fc: FlightRuntime::start); valid() is false before.
struct TimeBase {
  std::int64_t t0_mono_ns{0};

  bool valid() const noexcept { return t0_mono_ns > 0; }
  std::int64_t runtime_from_monotonic(std::int64_t mono_ns) const noexcept {
    return saturating_sub(mono_ns, t0_mono_ns);
  }
  std::int64_t monotonic_from_runtime(std::int64_t runtime_ns) const noexcept {
    return saturating_add(runtime_ns, t0_mono_ns);
  }
};

/// Flight time (s since take-off) of a runtime instant.
inline double flight_time_s(std::int64_t runtime_ns, std::int64_t takeoff_ns) noexcept {
  return ns_to_s(saturating_sub(runtime_ns, takeoff_ns));
}

}  // namespace omav::hal
