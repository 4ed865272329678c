#pragma once
// Heap-allocation counter for tests: every test executable links the process's heap hook
// (app/runtime/heap_hook.hpp: operator new and, outside ASan/TSan builds, malloc, calloc,
// realloc, aligned_alloc, posix_memalign, ...) and HeapGuard counts the allocation calls made
// while it is alive (any thread).
#include <atomic>
#include <cstddef>

namespace omav::test {

/// Number of allocation calls since the process started (all threads).
std::size_t heap_allocations() noexcept;
/// False where the C allocator is not hooked (ASan/TSan builds): malloc is then not counted.
bool c_allocations_counted() noexcept;

/// Counts heap allocations made during its lifetime.
class HeapGuard {
 public:
  HeapGuard() noexcept : start_(heap_allocations()) {}
  std::size_t count() const noexcept { return heap_allocations() - start_; }

 private:
  std::size_t start_;
};

}  // namespace omav::test
