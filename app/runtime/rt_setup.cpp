#include "app/runtime/rt_setup.hpp"

#include <sys/mman.h>

#include <alloca.h>
#include <cerrno>
#include <cstring>

namespace omav::runtime {
namespace {
int sys_set_sched(pthread_t t, int policy, const sched_param* sp) {
  return pthread_setschedparam(t, policy, sp);
}
int sys_set_affinity(pthread_t t, std::size_t n, const cpu_set_t* set) {
  return pthread_setaffinity_np(t, n, set);
}
int sys_lock_all(int flags) { return mlockall(flags); }

std::string err_text(int e) { return std::string(std::strerror(e)); }
}  // namespace

RtOs RtOs::system() noexcept { return RtOs{&sys_set_sched, &sys_set_affinity, &sys_lock_all}; }

ThreadRtReport setup_this_thread(const char* name, const ThreadRtParams& p, const RtOs& os) {
  ThreadRtReport r;
  r.fifo_requested = p.fifo;
  r.cpu = p.cpu;
  const pthread_t self = pthread_self();
  if (p.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(p.cpu), &set);
    const int e = os.set_affinity(self, sizeof(set), &set);
    if (e != 0) {
      r.affinity_ok = false;
      r.warning += std::string("warning: thread '") + name + "': CPU affinity to cpu " +
                   std::to_string(p.cpu) + " refused (" + err_text(e) +
                   "); the thread may migrate between CPUs. ";
    }
  }
  if (p.fifo) {
    sched_param sp{};
    sp.sched_priority = p.priority;
    const int e = os.set_sched(self, SCHED_FIFO, &sp);
    if (e == 0) {
      r.fifo_active = true;
      r.priority = p.priority;
    } else {
      sched_param other{};
      other.sched_priority = 0;
      os.set_sched(self, SCHED_OTHER, &other);
      r.warning += std::string("warning: thread '") + name + "': SCHED_FIFO priority " +
                   std::to_string(p.priority) + " not permitted (" + err_text(e) +
                   "); FALLING BACK TO SCHED_OTHER, deadlines are not guaranteed. Grant "
                   "CAP_SYS_NICE or raise RLIMIT_RTPRIO (ulimit -r " +
                   std::to_string(p.priority) + ") to run real-time. ";
    }
  } else {
    sched_param other{};
    os.set_sched(self, SCHED_OTHER, &other);
  }
  if (p.prefault_stack_bytes > 0) {
    prefault_stack(p.prefault_stack_bytes);
    r.stack_prefaulted_bytes = p.prefault_stack_bytes;
  }
  if (!r.warning.empty() && r.warning.back() == ' ') r.warning.pop_back();
  return r;
}

ProcessRtReport setup_process(bool lock_memory, const RtOs& os) {
  ProcessRtReport r;
  if (!lock_memory) return r;
  if (os.lock_all(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.memory_locked = true;
  } else {
    const int e = errno;
    r.warning = "warning: mlockall(MCL_CURRENT|MCL_FUTURE) refused (" + err_text(e) +
                "); memory may be paged out and page faults can stall real-time threads. "
                "Grant CAP_IPC_LOCK or raise RLIMIT_MEMLOCK (ulimit -l unlimited).";
  }
  return r;
}

void prefault_stack(std::size_t bytes) noexcept {
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
  if (bytes > 0) p[bytes - 1] = 0;
}

int current_policy(int* priority) noexcept {
  int policy = 0;
  sched_param sp{};
  pthread_getschedparam(pthread_self(), &policy, &sp);
  if (priority) *priority = sp.sched_priority;
  return policy;
}

}  // namespace omav::runtime
