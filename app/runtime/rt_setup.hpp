#pragma once
// Real-time setup of the calling thread and of the process: SCHED_FIFO priority, CPU
// affinity, mlockall(MCL_CURRENT|MCL_FUTURE) and a pre-faulted stack. Called at start-up,
// before arming (these may make syscalls and format warnings). The OS calls go through an
// injectable table so the fallback path is testable; what is refused yields a warning and
// a SCHED_OTHER fallback, never a silent failure.
#include <pthread.h>
#include <sched.h>

#include <cstddef>
#include <string>

#include "app/runtime/runtime_params.hpp"

namespace omav::runtime {

/// The OS primitives rt_setup uses; the default table calls the real ones.
struct RtOs {
  int (*set_sched)(pthread_t, int policy, const sched_param*);  // returns an errno value
  int (*set_affinity)(pthread_t, std::size_t, const cpu_set_t*); // returns an errno value
  int (*lock_all)(int flags);                                   // 0 or -1 with errno set
  static RtOs system() noexcept;
};

struct ThreadRtReport {
  bool fifo_requested{false};
  bool fifo_active{false};      // the thread really runs SCHED_FIFO
  int priority{0};
  bool affinity_ok{true};
  int cpu{-1};
  std::size_t stack_prefaulted_bytes{0};
  std::string warning;          // empty if everything requested was granted
};

struct ProcessRtReport {
  bool memory_locked{false};
  std::string warning;
};

/// Apply p to the calling thread. On refusal of SCHED_FIFO, sets SCHED_OTHER explicitly
/// and explains in `warning` how to grant it.
ThreadRtReport setup_this_thread(const char* thread_name, const ThreadRtParams& p,
                                 const RtOs& os = RtOs::system());

/// mlockall(MCL_CURRENT|MCL_FUTURE) if requested; a warning when refused.
ProcessRtReport setup_process(bool lock_memory, const RtOs& os = RtOs::system());

/// Touch `bytes` of the calling thread's stack so later growth does not page-fault.
void prefault_stack(std::size_t bytes) noexcept;

/// The scheduling policy the calling thread actually has (SCHED_FIFO, SCHED_OTHER, ...).
int current_policy(int* priority = nullptr) noexcept;

}  // namespace omav::runtime
