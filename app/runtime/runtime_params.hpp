#pragma once
// Plain configuration of the onboard runtime (parsed from config/omav.yaml `runtime:` by
// app/config/runtime_config.cpp). No behaviour here.
#include <cstddef>
#include <cstdint>

#include "app/flight/failsafe_params.hpp"

namespace omav::runtime {

/// Real-time attributes of one thread. Each is attempted; what the OS refuses is reported
/// with a warning and the thread falls back to SCHED_OTHER (never silently).
struct ThreadRtParams {
  bool fifo{true};                         // SCHED_FIFO at `priority`, else SCHED_OTHER
  int priority{80};                        // 1..99 (SCHED_FIFO)
  int cpu{-1};                             // pin to this CPU; -1 = no affinity
  std::size_t prefault_stack_bytes{256 * 1024};  // stack touched before arming (0 = none)
  std::int64_t phase_ns{0};                // release offset from the common start
  std::int64_t output_phase_ns{-1};        // allocation only: second stage (HAL write); -1 none
};

/// Failsafe thresholds: defined with the flight step that uses them.
using FailsafeParams = flight::FailsafeParams;

struct RuntimeParams {
  double nmpc_rate_hz{100.0};
  double allocation_rate_hz{200.0};
  double sim_rate_hz{1000.0};      // --hal sim: plant stepping thread
  double status_rate_hz{1.0};      // status line
  bool lock_memory{true};          // mlockall(MCL_CURRENT | MCL_FUTURE)
  // Phases (config/omav.yaml runtime.threads): the plant samples at 0, the allocation
  // observes at 0.3 ms, the NMPC plans at 0.5 ms, the allocation outputs at 1.1 ms.
  ThreadRtParams nmpc{true, 79, 1, 256 * 1024, 500000, -1};
  ThreadRtParams allocation{true, 80, 0, 256 * 1024, 300000, 1100000};
  ThreadRtParams sim{true, 81, 0, 256 * 1024, 0, -1};  // with alloc: a frozen CPU0 stalls both
  FailsafeParams failsafe;
  /// The allocation thread's second stage relative to its first (-1: one stage).
  std::int64_t allocation_output_offset_ns() const noexcept {
    return allocation.output_phase_ns < 0 ? -1 : allocation.output_phase_ns - allocation.phase_ns;
  }
};

}  // namespace omav::runtime
