// omav_fc only: the process-wide heap and lock monitors (app/runtime/rt_monitor.hpp). Heap:
// app/runtime/heap_hook.cpp (operator new/delete and malloc/calloc/realloc/aligned_alloc/...,
// reported to rt_monitor). Locks: interposes pthread_mutex_lock/trylock and the rwlock
// acquisitions (std::mutex, std::shared_mutex and glibc callers through the PLT all land
// here) so lock acquisitions are reported to rt_monitor::note_lock(). After arming, any
// count attributed to a real-time thread is a violation of the real-time contract.
#include <pthread.h>

#include "app/runtime/heap_hook.hpp"
#include "app/runtime/rt_monitor.hpp"

namespace rtm = omav::runtime::rt_monitor;

namespace {
// The heap hook is the shared one (library omav_heap_hook, also linked by every test);
// referring to it here makes a binary with the lock hooks but without the heap hook fail to
// link instead of reporting zeros.
struct MarkInstalled {
  MarkInstalled() noexcept {
    if (omav::runtime::heap_hook::installed()) rtm::mark_hooks_installed();
  }
} g_mark;
}  // namespace

// glibc exports the implementations under these (compat-versioned) aliases too; binding to
// them with .symver avoids dlsym (which may allocate) and recursion into the hooks below.
extern "C" {
int omav_real_mutex_lock(pthread_mutex_t* m);
int omav_real_mutex_trylock(pthread_mutex_t* m);
int omav_real_rwlock_rdlock(pthread_rwlock_t* l);
int omav_real_rwlock_wrlock(pthread_rwlock_t* l);
}
// The aliases carry the architecture's base glibc symbol version.
#if defined(__aarch64__)
#define OMAV_GLIBC_BASE "GLIBC_2.17"
#elif defined(__x86_64__)
#define OMAV_GLIBC_BASE "GLIBC_2.2.5"
#else
#error "rt_hooks.cpp: add this architecture's base glibc symbol version"
#endif
__asm__(".symver omav_real_mutex_lock,__pthread_mutex_lock@" OMAV_GLIBC_BASE);
__asm__(".symver omav_real_mutex_trylock,__pthread_mutex_trylock@" OMAV_GLIBC_BASE);
__asm__(".symver omav_real_rwlock_rdlock,__pthread_rwlock_rdlock@" OMAV_GLIBC_BASE);
__asm__(".symver omav_real_rwlock_wrlock,__pthread_rwlock_wrlock@" OMAV_GLIBC_BASE);

extern "C" {
int pthread_mutex_lock(pthread_mutex_t* m) {
  rtm::note_lock();
  return omav_real_mutex_lock(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  rtm::note_lock();
  return omav_real_mutex_trylock(m);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) {
  rtm::note_lock();
  return omav_real_rwlock_rdlock(l);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* l) {
  rtm::note_lock();
  return omav_real_rwlock_wrlock(l);
}
}
