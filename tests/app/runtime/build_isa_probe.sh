#!/usr/bin/env bash
# build_isa_probe.sh PROBE — the load-time ISA check end to end (tests/app/runtime/tests.cmake).
# PROBE requires x86-64-v3. As a Nehalem (SSE4.2, no AVX) it must exit 70 before main, naming
# avx2 and fma; as a Haswell (AVX2, FMA, BMI2) it must reach main and exit 0.
set -u
probe="$1"
qemu="$(command -v qemu-x86_64 || true)"
[ -n "$qemu" ] || { echo "FAIL: qemu-x86_64 not found (apt-get install qemu-user; tools/omav test installs it)"; exit 1; }
fail=0
out="$("$qemu" -cpu Nehalem "$probe" 2>&1)"; rc=$?
echo "-cpu Nehalem: rc $rc: $out"
[ "$rc" -eq 70 ] || { echo "FAIL: expected exit 70 on a CPU without AVX2, got $rc"; fail=1; }
case "$out" in *"main reached"*) echo "FAIL: main ran on a CPU without the build's ISA"; fail=1 ;; esac
for f in avx avx2 fma bmi2; do
  echo "$out" | grep -q "lacks \[.*\b$f\b" || { echo "FAIL: '$f' not named as missing"; fail=1; }
done
echo "$out" | grep -q "lacks \[.*sse4.2" && { echo "FAIL: sse4.2 (which a Nehalem has) named as missing"; fail=1; }
out="$("$qemu" -cpu Haswell "$probe" 2>&1)"; rc=$?
echo "-cpu Haswell: rc $rc: $out"
[ "$rc" -eq 0 ] || { echo "FAIL: expected exit 0 on a CPU with AVX2/FMA/BMI2, got $rc"; fail=1; }
case "$out" in *"main reached, required [ sse3 ssse3 sse4.1 sse4.2 popcnt avx avx2 fma bmi bmi2 ]"*) ;;
  *) echo "FAIL: main not reached or the required list is not x86-64-v3's"; fail=1 ;; esac
[ "$fail" -eq 0 ] && echo "PASS"
exit "$fail"
