// A loop of exactly three instructions per turn (nop, dec, jnz), argv[1] turns: the known
// count tests/tools/qemu_icount_test.sh checks tools/qemu-icount against.
#include <cstdlib>
int main(int argc, char** argv) {
  long n = argc > 1 ? std::atol(argv[1]) : 1;
  __asm__ volatile("1:\n\tnop\n\tdec %0\n\tjnz 1b" : "+r"(n));
  return 0;
}
