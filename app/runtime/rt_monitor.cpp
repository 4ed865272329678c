#include "app/runtime/rt_monitor.hpp"

namespace omav::runtime::rt_monitor {
namespace {
// Constant-initialised, trivially destructible: safe to touch from inside operator new.
thread_local RtThreadSlot* tl_slot = nullptr;
std::atomic<bool> g_armed{false};
std::atomic<bool> g_hooks{false};
std::atomic<std::uint64_t> g_allocs{0};
std::atomic<std::uint64_t> g_locks{0};
}  // namespace

void attach_this_thread(RtThreadSlot* slot) noexcept { tl_slot = slot; }
void arm() noexcept {
  g_allocs.store(0, std::memory_order_relaxed);
  g_locks.store(0, std::memory_order_relaxed);
  g_armed.store(true, std::memory_order_release);
}
void disarm() noexcept { g_armed.store(false, std::memory_order_release); }
bool armed() noexcept { return g_armed.load(std::memory_order_acquire); }

void note_allocation() noexcept {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (RtThreadSlot* s = tl_slot) s->allocations.fetch_add(1, std::memory_order_relaxed);
}
void note_c_allocation() noexcept {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (RtThreadSlot* s = tl_slot) {
    s->allocations.fetch_add(1, std::memory_order_relaxed);
    s->c_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
void note_lock() noexcept {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_locks.fetch_add(1, std::memory_order_relaxed);
  if (RtThreadSlot* s = tl_slot) s->lock_calls.fetch_add(1, std::memory_order_relaxed);
}
std::uint64_t allocations_since_arm() noexcept { return g_allocs.load(std::memory_order_relaxed); }
std::uint64_t locks_since_arm() noexcept { return g_locks.load(std::memory_order_relaxed); }
bool hooks_installed() noexcept { return g_hooks.load(std::memory_order_relaxed); }
void mark_hooks_installed() noexcept { g_hooks.store(true, std::memory_order_relaxed); }

}  // namespace omav::runtime::rt_monitor
