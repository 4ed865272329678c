#include "app/omav_fc/monitor_self_test.hpp"

#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/runtime/heap_hook.hpp"
#include "app/runtime/rt_monitor.hpp"

namespace omav::fc {

int self_test_monitors() {
  runtime::RtThreadSlot slot;
  slot.name = "probe";
  runtime::rt_monitor::arm();
  std::thread t([&] {
    runtime::rt_monitor::attach_this_thread(&slot);
    auto* v = new std::vector<int>(10);
    delete v;
    runtime::heap_hook::probe_c_allocation();  // malloc + free: counted as c_allocations
    static std::mutex mu;
    { std::lock_guard<std::mutex> g(mu); }
    runtime::rt_monitor::attach_this_thread(nullptr);
  });
  t.join();
  runtime::rt_monitor::disarm();
  nlohmann::json j{{"hooks_installed", runtime::rt_monitor::hooks_installed()},
                   {"allocations", slot.allocations.load()},
                   {"c_allocations", slot.c_allocations.load()},
                   {"locks", slot.lock_calls.load()}};
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace omav::fc
