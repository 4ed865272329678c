#include "tests/support/alloc_counter.hpp"

#include "app/runtime/heap_hook.hpp"

std::size_t omav::test::heap_allocations() noexcept {
  return static_cast<std::size_t>(omav::runtime::heap_hook::total_allocations());
}
bool omav::test::c_allocations_counted() noexcept { return omav::runtime::heap_hook::c_allocations_hooked(); }
