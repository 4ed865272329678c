#pragma once
// Heap-allocation counter for tests: replaces the global operator new/delete of every
// test executable and counts calls made while a HeapGuard is alive (any thread).
#include <atomic>
#include <cstddef>

namespace omav::test {

/// Number of operator new calls since the process started (all threads).
std::size_t heap_allocations() noexcept;

/// Counts heap allocations made during its lifetime.
class HeapGuard {
 public:
  HeapGuard() noexcept : start_(heap_allocations()) {}
  std::size_t count() const noexcept { return heap_allocations() - start_; }

 private:
  std::size_t start_;
};

}  // namespace omav::test
