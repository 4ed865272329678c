#!/usr/bin/env bash
# tools/qemu-icount against a known count: qemu_icount_loop runs 3 instructions per turn, so
# 2000 turns count exactly 3000 instructions more than 1000 turns (same start-up path: the
# arguments have the same length).
set -u
tool="$1"; loop="$2"
a=$(QEMU=qemu-x86_64 "$tool" "$loop" 1000) || { echo "FAIL: qemu-icount failed"; exit 1; }
b=$(QEMU=qemu-x86_64 "$tool" "$loop" 2000) || { echo "FAIL: qemu-icount failed"; exit 1; }
echo "1000 turns: $a, 2000 turns: $b, difference $((b - a)) (expected 3000)"
[ $((b - a)) -eq 3000 ] || { echo "FAIL"; exit 1; }
echo PASS
