#include "app/runtime/thread_cpu_clock.hpp"

#include <time.h>

namespace omav::runtime {

double thread_cpu_us(void* /*ctx*/) noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace omav::runtime
