#pragma once
// Process-wide monitors proving that real-time threads neither allocate nor lock after
// arming. A real-time thread attaches a fixed slot once (before arming); the heap hook
// (app/runtime/heap_hook.cpp: operator new and the C allocator) and omav_fc's
// pthread_mutex_lock interposer (app/omav_fc/rt_hooks.cpp) call note_allocation() /
// note_c_allocation() / note_lock(), which count into the calling thread's slot while the
// monitor is armed. Threads without a slot, and everything before arm(), are counted only in
// the process-wide totals. All functions are noexcept, lock-free and allocation-free.
#include <atomic>
#include <cstdint>

namespace omav::runtime {

struct RtThreadSlot {
  const char* name{"rt"};
  std::atomic<std::uint64_t> allocations{0};    // operator new + C allocator calls after arming
  std::atomic<std::uint64_t> c_allocations{0};  // of which malloc/calloc/realloc/... calls
  std::atomic<std::uint64_t> lock_calls{0};   // mutex/rwlock acquisitions after arming
};

namespace rt_monitor {

/// Attach the calling thread to slot (nullptr detaches). Real-time safe.
void attach_this_thread(RtThreadSlot* slot) noexcept;
/// Start / stop counting into slots.
void arm() noexcept;
void disarm() noexcept;
bool armed() noexcept;

/// Hooks, called by the heap hook (operator new / the C allocator) and the lock
/// interposers. Real-time safe.
void note_allocation() noexcept;
void note_c_allocation() noexcept;  // counts as an allocation and as a C allocation
void note_lock() noexcept;

/// Totals since arm() over all threads (attached or not).
std::uint64_t allocations_since_arm() noexcept;
std::uint64_t locks_since_arm() noexcept;

/// True if the binary installed the hooks (they call mark_hooks_installed()).
bool hooks_installed() noexcept;
void mark_hooks_installed() noexcept;

}  // namespace rt_monitor
}  // namespace omav::runtime
