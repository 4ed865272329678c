// omav_fc only: the process-wide heap and lock monitors (app/runtime/rt_monitor.hpp).
// Replaces the global operator new/delete so every allocation is reported to
// rt_monitor::note_allocation(), and interposes pthread_mutex_lock/trylock and the rwlock
// acquisitions (std::mutex, std::shared_mutex and glibc callers through the PLT all land
// here) so lock acquisitions are reported to rt_monitor::note_lock(). After arming, any
// count attributed to a real-time thread is a violation of the real-time contract.
#include <pthread.h>

#include <cstdlib>
#include <new>

#include "app/runtime/rt_monitor.hpp"

namespace rtm = omav::runtime::rt_monitor;

namespace {
void* counted(std::size_t n) {
  rtm::note_allocation();
  if (n == 0) n = 1;
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
void* counted_aligned(std::size_t n, std::size_t a) {
  rtm::note_allocation();
  if (n == 0) n = a;
  n = (n + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, n)) return p;
  throw std::bad_alloc();
}
struct MarkInstalled {
  MarkInstalled() noexcept { rtm::mark_hooks_installed(); }
} g_mark;
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  rtm::note_allocation();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  rtm::note_allocation();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_aligned(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_aligned(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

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
