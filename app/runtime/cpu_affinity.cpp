#include "app/runtime/cpu_affinity.hpp"

#include <pthread.h>

#include <cerrno>

#include <cstring>

namespace omav::runtime {

int pin_this_thread(int cpu) noexcept {
  if (cpu < 0) return 0;
  if (cpu >= CPU_SETSIZE) return EINVAL;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

std::string pin_this_thread_or_warn(const char* thread_name, int cpu) {
  const int e = pin_this_thread(cpu);
  if (e == 0) return {};
  return std::string("warning: thread '") + thread_name + "': CPU affinity to cpu " + std::to_string(cpu) +
         " refused (" + std::strerror(e) + "); it runs on any CPU";
}

ScopedThreadCpu::ScopedThreadCpu(int cpu) noexcept {
  if (cpu < 0) return;
  if (pthread_getaffinity_np(pthread_self(), sizeof(saved_), &saved_) != 0) {
    error_ = EINVAL;
    return;
  }
  error_ = pin_this_thread(cpu);
  restore_ = error_ == 0;
}

ScopedThreadCpu::~ScopedThreadCpu() {
  if (restore_) pthread_setaffinity_np(pthread_self(), sizeof(saved_), &saved_);
}

}  // namespace omav::runtime
