#pragma once
// CPU time of omav_fc's DDS threads for runtime.json "dds.cpu" (issue 13; docs/ros2-wire.md
// "CPU of the DDS threads"). ThreadCpuMeter: the io and the command thread each own one and
// call start() once, then begin()/end() around the work of every wake-up (not around the
// wait): per-wake-up CPU (CLOCK_THREAD_CPUTIME_ID, 1 µs histogram bins up to 1 ms) and, at
// finish(), the thread's whole CPU time against its wall time. Cyclone's own threads (recv,
// dq.*, tev, gc, lease, ...) are read from /proc/self/task at report time (cyclone_threads_cpu).
// begin()/end() are noexcept, heap-free, one clock read each; the rest is start-up/report only.
#include <atomic>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "app/runtime/histogram.hpp"

namespace omav::fc {

class ThreadCpuMeter {
 public:
  /// On the measured thread, before its loop.
  void start() noexcept;
  /// On the measured thread: a wake-up's work begins / ends.
  void begin() noexcept;
  void end() noexcept;
  /// On the measured thread, after its loop: total CPU and wall time.
  void finish() noexcept;
  /// {cpu_s, wall_s, cpu_percent, wakeups, per_wakeup_cpu_us {n,p50,p99,p999,max}} (after finish()).
  nlohmann::json summary() const;

 private:
  runtime::LatencyHistogram per_wakeup_;
  std::int64_t cpu0_ns_{0}, wall0_ns_{0}, begin_ns_{0};
  std::atomic<std::int64_t> cpu_ns_{0}, wall_ns_{0};
  std::atomic<std::uint64_t> wakeups_{0};
};

/// CPU seconds (utime + stime, clock ticks) of this process's threads whose name is not one of
/// omav_fc's own, grouped by name: Cyclone's threads and any other library thread. Non-RT
/// (reads /proc/self/task/*/stat); {} where /proc is not readable.
nlohmann::json cyclone_threads_cpu();

/// The same threads' allowed CPUs (/proc/self/task/*/status Cpus_allowed_list, e.g. "1" or
/// "0-1"), grouped by name: {name: [list, ...]} with each distinct list once. Non-RT, report time.
nlohmann::json cyclone_threads_affinity();

}  // namespace omav::fc
