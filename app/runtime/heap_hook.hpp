#pragma once
// The process's one heap-allocation hook (library omav_heap_hook, linked by omav_fc and by
// every test executable through tests/support/alloc_counter): replaces the global operator
// new/delete and — outside sanitizer builds — the C allocator's entry points malloc, calloc,
// realloc, reallocarray, aligned_alloc, posix_memalign, memalign, valloc and pvalloc, which
// forward to glibc's own implementation (__libc_malloc & co., no dlsym). Every allocation call
// is counted here (process-wide, from start-up) and reported to rt_monitor (per real-time
// thread, after arming). free/delete are not counted.
//
// Under AddressSanitizer / ThreadSanitizer the sanitizer owns malloc (its interceptors must
// see every allocation), so only operator new is replaced and C allocations are not seen:
// c_allocations_hooked() is false there.
#include <cstdint>

namespace omav::runtime::heap_hook {

/// Allocation calls since the process started, all threads (operator new + C allocator).
std::uint64_t total_allocations() noexcept;
/// The C allocator's share of total_allocations() (malloc, calloc, realloc, ...).
std::uint64_t total_c_allocations() noexcept;
/// True if the C allocator's entry points are hooked (false under ASan/TSan).
bool c_allocations_hooked() noexcept;
/// True: the hook is linked in (rt_hooks.cpp refers to it so omav_fc cannot lose it).
bool installed() noexcept;
/// One malloc + free through the hooked entry points (--self-test-monitors).
void probe_c_allocation() noexcept;

}  // namespace omav::runtime::heap_hook
