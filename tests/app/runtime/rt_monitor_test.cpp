#include "app/runtime/rt_monitor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace omav::runtime {
namespace {

void spin_until(const std::atomic<bool>& f) {
  while (!f.load(std::memory_order_acquire)) std::this_thread::yield();
}

// The test binary's heap hook reports real allocations to the monitor too (std::thread's
// start-up allocates), so the threads are started before arm() and released by a flag: between
// arm() and disarm() only the notes below run.
TEST(RtMonitor, CountsOnlyAfterArmingAndOnlyIntoTheAttachedThreadsSlot) {
  RtThreadSlot rt;
  rt.name = "rt";
  rt_monitor::disarm();
  std::thread a([&] {
    rt_monitor::attach_this_thread(&rt);
    rt_monitor::note_allocation();  // before arming: not counted
    rt_monitor::note_c_allocation();
    rt_monitor::note_lock();
  });
  a.join();
  EXPECT_EQ(rt.allocations.load(), 0u);

  std::atomic<bool> go{false}, b_done{false}, c_done{false};
  std::thread b([&] {
    rt_monitor::attach_this_thread(&rt);
    spin_until(go);
    rt_monitor::note_allocation();
    rt_monitor::note_allocation();
    rt_monitor::note_c_allocation();
    rt_monitor::note_lock();
    rt_monitor::attach_this_thread(nullptr);
    rt_monitor::note_allocation();  // detached: only in the total
    b_done.store(true, std::memory_order_release);
  });
  std::thread c([&] {  // an unmonitored thread
    spin_until(go);
    rt_monitor::note_lock();
    c_done.store(true, std::memory_order_release);
  });
  rt_monitor::arm();
  go.store(true, std::memory_order_release);
  spin_until(b_done);
  spin_until(c_done);
  rt_monitor::disarm();
  b.join();
  c.join();
  EXPECT_EQ(rt.allocations.load(), 3u);
  EXPECT_EQ(rt.c_allocations.load(), 1u);
  EXPECT_EQ(rt.lock_calls.load(), 1u);
  EXPECT_EQ(rt_monitor::allocations_since_arm(), 4u);
  EXPECT_EQ(rt_monitor::locks_since_arm(), 2u);
  rt_monitor::note_allocation();  // disarmed again
  EXPECT_EQ(rt_monitor::allocations_since_arm(), 4u);
}

}  // namespace
}  // namespace omav::runtime
