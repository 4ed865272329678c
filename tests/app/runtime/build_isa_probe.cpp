// omav_build_isa_probe: linked with app/runtime's load-time ISA check and its flags file
// compiled for x86-64-v3 (tests/app/runtime/tests.cmake), whatever the build's own level. Under
// an emulated CPU without AVX2 (qemu-x86_64 -cpu Nehalem) the check must stop it before main
// (exit 70, the missing extensions named); with one that has them (-cpu Haswell) main runs.
#include <cstdio>

#include "app/runtime/build_isa.hpp"

int main() {
  std::printf("build_isa_probe: main reached, required [%s ]\n", omav::runtime::build_isa_required());
  return 0;
}
