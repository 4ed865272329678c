#include "app/runtime/rt_monitor.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace omav::runtime {
namespace {

TEST(RtMonitor, CountsOnlyAfterArmingAndOnlyIntoTheAttachedThreadsSlot) {
  RtThreadSlot rt;
  rt.name = "rt";
  rt_monitor::disarm();
  std::thread a([&] {
    rt_monitor::attach_this_thread(&rt);
    rt_monitor::note_allocation();  // before arming: not counted
    rt_monitor::note_lock();
  });
  a.join();
  EXPECT_EQ(rt.allocations.load(), 0u);

  rt_monitor::arm();
  std::thread b([&] {
    rt_monitor::attach_this_thread(&rt);
    rt_monitor::note_allocation();
    rt_monitor::note_allocation();
    rt_monitor::note_lock();
    rt_monitor::attach_this_thread(nullptr);
    rt_monitor::note_allocation();  // detached: only in the total
  });
  b.join();
  std::thread c([] { rt_monitor::note_lock(); });  // an unmonitored thread
  c.join();
  rt_monitor::disarm();
  EXPECT_EQ(rt.allocations.load(), 2u);
  EXPECT_EQ(rt.lock_calls.load(), 1u);
  EXPECT_EQ(rt_monitor::allocations_since_arm(), 3u);
  EXPECT_EQ(rt_monitor::locks_since_arm(), 2u);
  rt_monitor::note_allocation();  // disarmed again
  EXPECT_EQ(rt_monitor::allocations_since_arm(), 3u);
}

}  // namespace
}  // namespace omav::runtime
