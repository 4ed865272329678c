#pragma once
// The one age rule for state samples: the observer gate (FlightStep::observe), the control
// step (ControlTask) and the failsafe machine all ask classify_age(). A sample is usable
// while now − stamp lies in [−future_tolerance, stale_after]: older is stale, and a stamp in
// the future (a sender's clock jump, a forged packet) is never "fresh for ever" — it is
// refused like a stale one, so it cannot switch the stale-state failsafe off.
#include <cstdint>

#include "hal/time_base.hpp"

namespace omav::flight {

struct StateAgeRule {
  std::int64_t stale_after_ns{30'000'000};       // FailsafeParams::stale_state_periods NMPC periods
  std::int64_t future_tolerance_ns{5'000'000};   // one allocation period: stamps precede reads
};

enum class SampleAge : std::uint8_t { kFresh = 0, kStale, kFuture };

/// Classify a sample stamped stamp_ns at now_ns (both runtime time), in exact integer ns;
/// any pair of int64 stamps (INT64_MIN, INT64_MAX) classifies without overflow.
inline SampleAge classify_age(std::int64_t now_ns, std::int64_t stamp_ns, const StateAgeRule& r) noexcept {
  const std::int64_t age_ns = hal::saturating_sub(now_ns, stamp_ns);
  if (age_ns < -r.future_tolerance_ns) return SampleAge::kFuture;
  if (age_ns > r.stale_after_ns) return SampleAge::kStale;
  return SampleAge::kFresh;
}

inline const char* to_string(SampleAge a) noexcept {
  switch (a) {
    case SampleAge::kFresh: return "fresh";
    case SampleAge::kStale: return "stale";
    case SampleAge::kFuture: return "future";
  }
  return "unknown";
}

}  // namespace omav::flight
