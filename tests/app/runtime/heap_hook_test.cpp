// The shared heap hook (app/runtime/heap_hook.cpp), as linked into this test like into omav_fc:
// C allocations of a monitored thread reach its rt_monitor slot and the tests' HeapGuard, and
// operator new counts once (not once more for the malloc under it).
#include "app/runtime/heap_hook.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <thread>

#include "app/runtime/rt_monitor.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::runtime {
namespace {

// Through volatile pointers, so the compiler cannot elide a malloc/free pair.
void* (*volatile p_malloc)(std::size_t) = &std::malloc;
void* (*volatile p_calloc)(std::size_t, std::size_t) = &std::calloc;
void* (*volatile p_realloc)(void*, std::size_t) = &std::realloc;
void* (*volatile p_aligned_alloc)(std::size_t, std::size_t) = &std::aligned_alloc;
int (*volatile p_posix_memalign)(void**, std::size_t, std::size_t) = &posix_memalign;
void (*volatile p_free)(void*) = &std::free;

void spin_until(const std::atomic<bool>& f) {
  while (!f.load(std::memory_order_acquire)) std::this_thread::yield();
}

// Runs body in a thread attached to slot while the monitor is armed; the thread is started
// before arm() (std::thread's start-up allocates) and released by a flag.
template <typename Body>
void run_monitored(RtThreadSlot& slot, Body body) {
  std::atomic<bool> go{false}, done{false};
  std::thread t([&] {
    rt_monitor::attach_this_thread(&slot);
    spin_until(go);
    body();
    rt_monitor::attach_this_thread(nullptr);
    done.store(true, std::memory_order_release);
  });
  rt_monitor::arm();
  go.store(true, std::memory_order_release);
  spin_until(done);
  rt_monitor::disarm();
  t.join();
}

TEST(HeapHook, IsLinkedIntoTheTests) { EXPECT_TRUE(heap_hook::installed()); }

TEST(HeapHook, CountsEachCAllocationOfAMonitoredThread) {
  if (!heap_hook::c_allocations_hooked()) GTEST_SKIP() << "sanitizer build: ASan/TSan own malloc (heap_hook.hpp)";
  RtThreadSlot slot;
  bool all_ok = false;
  run_monitored(slot, [&] {
    void* a = p_malloc(24);                // 1
    void* b = p_calloc(4, 8);              // 2
    void* c = p_realloc(nullptr, 16);      // 3
    c = p_realloc(c, 4096);                // 4
    void* d = p_aligned_alloc(64, 128);    // 5
    void* e = nullptr;
    const int rc = p_posix_memalign(&e, 64, 100);  // 6
    all_ok = a && b && c && d && e && rc == 0 && reinterpret_cast<std::uintptr_t>(d) % 64 == 0 &&
             reinterpret_cast<std::uintptr_t>(e) % 64 == 0;
    for (void* p : {a, b, c, d, e}) p_free(p);  // free is not an allocation
  });
  EXPECT_TRUE(all_ok);
  EXPECT_EQ(slot.c_allocations.load(), 6u);
  EXPECT_EQ(slot.allocations.load(), 6u);
  EXPECT_EQ(rt_monitor::allocations_since_arm(), 6u);
}

TEST(HeapHook, OperatorNewCountsOnceAndNotAsACAllocation) {
  RtThreadSlot slot;
  run_monitored(slot, [] {
    int* volatile p = new int(3);
    delete p;
    int* volatile q = new int[5];
    delete[] q;
  });
  EXPECT_EQ(slot.allocations.load(), 2u);
  EXPECT_EQ(slot.c_allocations.load(), 0u);
}

TEST(HeapHook, HeapGuardSeesAMalloc) {
  if (!test::c_allocations_counted()) GTEST_SKIP() << "sanitizer build: ASan/TSan own malloc (heap_hook.hpp)";
  const std::uint64_t c0 = heap_hook::total_c_allocations();
  test::HeapGuard g;
  void* p = p_malloc(100);
  p_free(p);
  EXPECT_EQ(g.count(), 1u);
  EXPECT_EQ(heap_hook::total_c_allocations() - c0, 1u);
  heap_hook::probe_c_allocation();
  EXPECT_EQ(g.count(), 2u);
}

// The hook's own posix_memalign (under a sanitizer its allocator reports these as errors).
TEST(HeapHook, RejectsBadAlignmentsAsTheCLibraryDoes) {
  if (!heap_hook::c_allocations_hooked()) GTEST_SKIP() << "sanitizer build: ASan/TSan own malloc (heap_hook.hpp)";
  void* p = nullptr;
  EXPECT_EQ(p_posix_memalign(&p, 3, 16), EINVAL);  // not a power of two
  EXPECT_EQ(p_posix_memalign(&p, 2, 16), EINVAL);  // not a multiple of sizeof(void*)
  EXPECT_EQ(p, nullptr);
  void* q = p_malloc(0);  // as glibc: a unique pointer (or null), freeable
  p_free(q);
}

}  // namespace
}  // namespace omav::runtime
