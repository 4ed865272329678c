// omav_rt_burner — replays a periodic compute load: one SCHED_FIFO thread on a CPU that wakes
// every PERIOD µs (clock_nanosleep(TIMER_ABSTIME), as omav_fc's loops) and keeps the CPU busy
// for BURN µs, for SECONDS. tools/omav-jitter runs it next to cyclictest ("matched load") to
// show how much of the wake-up tail the machine adds merely because the CPUs do that much
// work, independently of omav_fc's code.
//   omav_rt_burner CPU PRIORITY PERIOD_US BURN_US SECONDS
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/rt_setup.hpp"

int main(int argc, char** argv) {
  using namespace omav::runtime;
  if (argc != 6) {
    std::fprintf(stderr, "usage: omav_rt_burner CPU PRIORITY PERIOD_US BURN_US SECONDS\n");
    return 2;
  }
  ThreadRtParams p;
  p.cpu = std::atoi(argv[1]);
  p.priority = std::atoi(argv[2]);
  const double period_us = std::atof(argv[3]);
  const double burn_us = std::atof(argv[4]);
  const double seconds = std::atof(argv[5]);
  if (!(period_us > 0.0) || !(burn_us >= 0.0) || burn_us >= period_us || !(seconds > 0.0) || p.priority < 1 ||
      p.priority > 99) {
    std::fprintf(stderr, "omav_rt_burner: need PERIOD_US > BURN_US >= 0, SECONDS > 0, PRIORITY in 1..99\n");
    return 2;
  }
  const ThreadRtReport r = setup_this_thread("burner", p);
  if (!r.warning.empty()) std::fprintf(stderr, "omav_rt_burner: %s\n", r.warning.c_str());
  LoopHealth h;
  h.name = "burner";
  h.period_ns = static_cast<std::int64_t>(period_us * 1e3);
  const auto burn_ns = static_cast<std::int64_t>(burn_us * 1e3);
  const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(seconds * 1e9);
  std::atomic<bool> stop{false};
  volatile double x = 1.0;
  PeriodicLoop loop(h);
  loop.run(stop, [&](const Tick& t) noexcept {
    while (monotonic_ns() < t.wake_ns + burn_ns) x = x * 1.0000001 + 1e-9;
    if (t.wake_ns >= end) stop.store(true);
  });
  return 0;
}
