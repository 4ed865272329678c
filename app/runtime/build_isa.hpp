#pragma once
// The instruction set this build was compiled for (OMAV_MARCH / OMAV_NATIVE, issue 14) against
// the CPU it runs on. A tuned binary (e.g. x86-64-v3: AVX2, FMA) started on a CPU without one
// of those extensions would not fail at start-up but at the first such instruction, which may
// sit in a branch reached only in flight (a failsafe, an active bound): SIGILL mid-air. So
// every binary linking omav_runtime checks at load time (a constructor that runs before the
// C++ static initialisers, in a file compiled for the baseline ISA) and exits with status 70
// and a message naming the missing extensions before any tuned code runs.
// x86-64 only (GCC/Clang __builtin_cpu_supports); elsewhere nothing is checked.
#include <string>

namespace omav::runtime {

/// The ISA extensions this build requires beyond the x86-64 baseline, e.g. "avx avx2 fma"
/// ("" for a baseline or non-x86 build).
const char* build_isa_required() noexcept;

/// The extensions of `required` (space-separated names) that `cpu_has` lacks, space-separated, into out[0..cap) (NUL-terminated,
/// truncated to fit); returns the number of missing extensions. cpu_has(name) takes
/// __builtin_cpu_supports names ("avx2", "fma", "avx512f", ...). No allocation, no C++ runtime
/// (the load-time check calls it before the static initialisers).
int isa_missing(const char* required, bool (*cpu_has)(const char* name), char* out, unsigned cap) noexcept;

/// The same as a string ("" if none is missing).
std::string isa_missing(const char* required, bool (*cpu_has)(const char* name));

/// isa_missing(build_isa_required(), <this CPU>): what this build needs and this CPU lacks.
std::string build_isa_missing_here();

}  // namespace omav::runtime
