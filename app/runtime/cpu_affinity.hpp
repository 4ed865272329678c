#pragma once
// CPU affinity of non-real-time threads (the DDS node's, issue 13; docs/runtime-measurements.md
// "With DDS traffic"): pin the calling thread to one CPU, or pin it only for a scope so
// that the threads a library starts inside it (Cyclone DDS creates its receive, delivery,
// timed-event and gc threads when the first participant is made) inherit the CPU.
// Why: on loopback, the receiving half of a send runs as a softirq on the *sender's* CPU with
// preemption off, so a DDS thread sharing a CPU with a SCHED_FIFO loop delays that loop's
// wake-up by the length of the network path. Start-up and thread entry only (syscalls).
#include <sched.h>

#include <string>

namespace omav::runtime {

/// Pin the calling thread to `cpu` (< 0: leave it as it is). Returns 0 or the errno value
/// (EINVAL for a CPU the machine does not have or the cpuset does not allow).
int pin_this_thread(int cpu) noexcept;

/// "" if pin_this_thread(cpu) succeeded, else a warning naming the thread, the CPU and the reason.
std::string pin_this_thread_or_warn(const char* thread_name, int cpu);

/// The calling thread's affinity set to `cpu` for the object's lifetime, then restored
/// (threads created meanwhile keep `cpu`). cpu < 0: does nothing.
class ScopedThreadCpu {
 public:
  explicit ScopedThreadCpu(int cpu) noexcept;
  ~ScopedThreadCpu();
  ScopedThreadCpu(const ScopedThreadCpu&) = delete;
  ScopedThreadCpu& operator=(const ScopedThreadCpu&) = delete;
  /// 0 if the affinity was applied (or cpu < 0), else the errno value.
  int error() const noexcept { return error_; }

 private:
  cpu_set_t saved_{};
  bool restore_{false};
  int error_{0};
};

}  // namespace omav::runtime
