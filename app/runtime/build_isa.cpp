// Compiled for the baseline ISA whatever OMAV_MARCH says (app/runtime/CMakeLists.txt): this
// file's code must run on the CPUs the check is meant to turn away.
#include "app/runtime/build_isa.hpp"

#include <unistd.h>

#include <cstring>

namespace omav::runtime {
namespace detail {
extern const char* const kBuildIsaRequired;
}  // namespace detail

namespace {

bool cpu_has_here(const char* name) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  // __builtin_cpu_supports needs a literal: one per name build_isa_flags.cpp can produce.
  if (std::strcmp(name, "sse3") == 0) return __builtin_cpu_supports("sse3");
  if (std::strcmp(name, "ssse3") == 0) return __builtin_cpu_supports("ssse3");
  if (std::strcmp(name, "sse4.1") == 0) return __builtin_cpu_supports("sse4.1");
  if (std::strcmp(name, "sse4.2") == 0) return __builtin_cpu_supports("sse4.2");
  if (std::strcmp(name, "popcnt") == 0) return __builtin_cpu_supports("popcnt");
  if (std::strcmp(name, "avx") == 0) return __builtin_cpu_supports("avx");
  if (std::strcmp(name, "avx2") == 0) return __builtin_cpu_supports("avx2");
  if (std::strcmp(name, "fma") == 0) return __builtin_cpu_supports("fma");
  if (std::strcmp(name, "bmi") == 0) return __builtin_cpu_supports("bmi");
  if (std::strcmp(name, "bmi2") == 0) return __builtin_cpu_supports("bmi2");
  if (std::strcmp(name, "avx512f") == 0) return __builtin_cpu_supports("avx512f");
  if (std::strcmp(name, "avx512vl") == 0) return __builtin_cpu_supports("avx512vl");
  if (std::strcmp(name, "avx512bw") == 0) return __builtin_cpu_supports("avx512bw");
  if (std::strcmp(name, "avx512dq") == 0) return __builtin_cpu_supports("avx512dq");
  if (std::strcmp(name, "avx512cd") == 0) return __builtin_cpu_supports("avx512cd");
#endif
  (void)name;
  return false;
}

// Before the C++ static initialisers (priority 101 < the default 65535), which may already be
// tuned code. Plain C only (no std::string: its inline members could be the tuned copies).
__attribute__((constructor(101))) void check_build_isa_at_load() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();  // constructors may run before libgcc's own CPU detection
#endif
  char missing[160];
  if (isa_missing(build_isa_required(), &cpu_has_here, missing, sizeof missing) == 0) return;
  const char* parts[] = {"omav: this binary was built for a CPU with [", build_isa_required(),
                         " ] (OMAV_MARCH / OMAV_NATIVE), this CPU lacks [", missing,
                         "]: rebuild without OMAV_MARCH/OMAV_NATIVE or for a level this CPU has "
                         "(docs/nmpc-measurements.md). Refusing to start.\n"};
  for (const char* p : parts) {
    const ssize_t r = ::write(2, p, std::strlen(p));
    (void)r;
  }
  ::_exit(70);
}

}  // namespace

const char* build_isa_required() noexcept { return detail::kBuildIsaRequired; }

int isa_missing(const char* required, bool (*cpu_has)(const char* name), char* out, unsigned cap) noexcept {
  int n = 0;
  unsigned len = 0;
  if (cap > 0) out[0] = '\0';
  const char* p = required;
  char name[16];
  while (*p != '\0') {
    while (*p == ' ') ++p;
    unsigned k = 0;
    while (*p != '\0' && *p != ' ') {
      if (k + 1 < sizeof name) name[k++] = *p;
      ++p;
    }
    name[k] = '\0';
    if (k == 0 || cpu_has(name)) continue;
    ++n;
    for (const char* c = n > 1 ? " " : ""; *c != '\0' && len + 1 < cap; ++c) out[len++] = *c;
    for (const char* c = name; *c != '\0' && len + 1 < cap; ++c) out[len++] = *c;
    if (cap > 0) out[len] = '\0';
  }
  return n;
}

std::string isa_missing(const char* required, bool (*cpu_has)(const char* name)) {
  char buf[256];
  isa_missing(required, cpu_has, buf, sizeof buf);
  return buf;
}

std::string build_isa_missing_here() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
#endif
  return isa_missing(build_isa_required(), &cpu_has_here);
}

}  // namespace omav::runtime
