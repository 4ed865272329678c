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
};

/// Failsafe thresholds: defined with the flight step that uses them.
using FailsafeParams = flight::FailsafeParams;

struct RuntimeParams {
  double nmpc_rate_hz{100.0};
  double allocation_rate_hz{200.0};
  double sim_rate_hz{1000.0};      // --hal sim: plant stepping thread
  double status_rate_hz{1.0};      // status line
  bool lock_memory{true};          // mlockall(MCL_CURRENT | MCL_FUTURE)
  // Phases: the plant steps at 0, the NMPC reads the sample 0.2 ms later, the allocation
  // applies its trajectory at 1.5 ms, so no two threads of a CPU wake together.
  ThreadRtParams nmpc{true, 79, 1, 256 * 1024, 200000};
  ThreadRtParams allocation{true, 80, 0, 256 * 1024, 1500000};
  ThreadRtParams sim{true, 81, 0, 256 * 1024, 0};  // with alloc: a frozen CPU0 stalls both
  FailsafeParams failsafe;
};

}  // namespace omav::runtime
