// The replacement operator new/delete and C allocator entry points (heap_hook.hpp). Each
// allocation counts once: operator new calls glibc's __libc_malloc directly, not the hooked
// malloc. Compiled with -fno-builtin (app/runtime/CMakeLists.txt) so the compiler does not
// treat these definitions or the probe's malloc/free pair as the builtins.
#include "app/runtime/heap_hook.hpp"

#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#include "app/runtime/rt_monitor.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define OMAV_HOOK_C_ALLOCATOR 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define OMAV_HOOK_C_ALLOCATOR 0
#endif
#endif
#ifndef OMAV_HOOK_C_ALLOCATOR
#define OMAV_HOOK_C_ALLOCATOR 1
#endif

namespace rtm = omav::runtime::rt_monitor;

namespace {
// Constant-initialised, trivially destructible: safe from inside the allocator.
std::atomic<std::uint64_t> g_total{0};
std::atomic<std::uint64_t> g_c_total{0};

void note_new() noexcept {
  g_total.fetch_add(1, std::memory_order_relaxed);
  rtm::note_allocation();
}
}  // namespace

#if OMAV_HOOK_C_ALLOCATOR
// glibc's allocator under its exported internal names (GLIBC_2.2.5 / GLIBC_2.17 on aarch64).
extern "C" {
void* __libc_malloc(std::size_t n);
void __libc_free(void* p);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t align, std::size_t n);
void* __libc_valloc(std::size_t n);
void* __libc_pvalloc(std::size_t n);
}

namespace {
void* raw_malloc(std::size_t n) noexcept { return __libc_malloc(n); }
void* raw_aligned(std::size_t a, std::size_t n) noexcept { return __libc_memalign(a, n); }
void note_c() noexcept {
  g_total.fetch_add(1, std::memory_order_relaxed);
  g_c_total.fetch_add(1, std::memory_order_relaxed);
  rtm::note_c_allocation();
}
bool power_of_two(std::size_t a) noexcept { return a != 0 && (a & (a - 1)) == 0; }
}  // namespace

extern "C" {
void* malloc(std::size_t n) noexcept {
  note_c();
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(std::size_t n, std::size_t size) noexcept {
  note_c();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  note_c();
  return __libc_realloc(p, n);
}
void* reallocarray(void* p, std::size_t n, std::size_t size) noexcept {
  note_c();
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  return __libc_realloc(p, bytes);
}
void* memalign(std::size_t a, std::size_t n) noexcept {
  note_c();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  note_c();
  if (!power_of_two(a)) {
    errno = EINVAL;
    return nullptr;
  }
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  note_c();
  if (!power_of_two(a) || a % sizeof(void*) != 0) return EINVAL;
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) noexcept {
  note_c();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  note_c();
  return __libc_pvalloc(n);
}
}
#else
namespace {
void* raw_malloc(std::size_t n) noexcept { return std::malloc(n); }
void* raw_aligned(std::size_t a, std::size_t n) noexcept { return std::aligned_alloc(a, (n + a - 1) / a * a); }
}  // namespace
#endif

namespace omav::runtime::heap_hook {
std::uint64_t total_allocations() noexcept { return g_total.load(std::memory_order_relaxed); }
std::uint64_t total_c_allocations() noexcept { return g_c_total.load(std::memory_order_relaxed); }
bool c_allocations_hooked() noexcept { return OMAV_HOOK_C_ALLOCATOR != 0; }
bool installed() noexcept { return true; }
void probe_c_allocation() noexcept {
  void* volatile p = std::malloc(16);
  std::free(p);
}
}  // namespace omav::runtime::heap_hook

namespace {
void* counted_new(std::size_t n) {
  note_new();
  if (n == 0) n = 1;
  if (void* p = raw_malloc(n)) return p;
  throw std::bad_alloc();
}
void* counted_new_aligned(std::size_t n, std::size_t a) {
  note_new();
  if (n == 0) n = a;
  if (void* p = raw_aligned(a, n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note_new();
  return raw_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note_new();
  return raw_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_new_aligned(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
