#!/usr/bin/env bash
# check_elf.sh [--static-libstdcxx] [--allow REGEX]... FILE...
# Asserts that every FILE is an aarch64 (AArch64, ELF64, little-endian) Linux executable that
# uses the standard aarch64 glibc loader, and that its DT_NEEDED runtime dependencies are
# only the C runtime (libc, libm, the loader) plus libstdc++/libgcc_s — the latter two
# forbidden with --static-libstdcxx. Extra allowed NEEDED entries: --allow REGEX.
# --max-glibc X.Y: fail if a symbol needs a newer glibc than the target's (its distribution).
# Prints one "NEEDED <file>: ..." line per file. Exit 1 on the first violation.
set -euo pipefail
allowed='^(libc\.so\.6|libm\.so\.6|ld-linux-aarch64\.so\.1|libstdc\+\+\.so\.6|libgcc_s\.so\.1)$'
static=0
max_glibc=""
files=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --static-libstdcxx) static=1; shift ;;
    --allow) allowed="${allowed%)\$}|$2)\$"; shift 2 ;;
    --max-glibc) max_glibc="$2"; shift 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
[[ ${#files[@]} -gt 0 ]] || { echo "usage: $0 [--static-libstdcxx] [--allow RE] FILE..." >&2; exit 2; }
command -v readelf >/dev/null || { echo "check_elf: readelf not found (binutils)" >&2; exit 1; }
command -v file >/dev/null || { echo "check_elf: file(1) not found (apt-get install file)" >&2; exit 1; }

fail() { echo "FAIL $f: $*" >&2; exit 1; }
for f in "${files[@]}"; do
  [[ -f "$f" ]] || fail "missing"
  desc=$(file -b "$f")
  [[ "$desc" == *"ELF 64-bit LSB"* && "$desc" == *"ARM aarch64"* ]] || fail "file(1) says: $desc"
  hdr=$(readelf -h "$f")
  grep -Eq 'Class:[[:space:]]+ELF64' <<<"$hdr" || fail "not ELF64"
  grep -Eq 'Machine:[[:space:]]+AArch64' <<<"$hdr" || fail "readelf machine is not AArch64"
  grep -Eq 'Type:[[:space:]]+(EXEC|DYN)' <<<"$hdr" || fail "not an executable"
  interp=$(readelf -l "$f" | sed -n 's/.*Requesting program interpreter: \(.*\)\]/\1/p')
  [[ -z "$interp" || "$interp" == "/lib/ld-linux-aarch64.so.1" ]] || fail "interpreter $interp"
  needed=$(readelf -d "$f" | sed -n 's/.*(NEEDED).*Shared library: \[\(.*\)\]/\1/p' | tr '\n' ' ')
  for lib in $needed; do
    [[ "$lib" =~ $allowed ]] || fail "unexpected runtime dependency $lib (NEEDED: $needed)"
    if [[ $static -eq 1 && ( "$lib" == libstdc++* || "$lib" == libgcc_s* ) ]]; then
      fail "$lib is NEEDED although libstdc++ should be linked statically"
    fi
  done
  echo "OK $f: ${desc%%,*}, $(grep -E 'Machine:' <<<"$hdr" | sed 's/ *Machine: *//'), interpreter ${interp:-none}"
  # Newest symbol versions required: the oldest target libc/libstdc++ the binary runs on.
  vers=$(readelf -V "$f" | grep -oE '(GLIBC|GLIBCXX|CXXABI|GCC)_[0-9][0-9.]*' | sort -t_ -k1,1 -k2,2V \
         | awk -F_ '{m[$1]=$0} END {for (k in m) printf "%s ", m[k]}')
  echo "NEEDED $(basename "$f"): ${needed:-(none)}"
  echo "REQUIRES $(basename "$f"): ${vers:-(no versioned symbols)}"
  if [[ -n "$max_glibc" ]]; then
    g=$(grep -oE 'GLIBC_[0-9.]+' <<<"$vers" | sed 's/GLIBC_//')
    if [[ -n "$g" && "$(printf '%s\n%s\n' "$g" "$max_glibc" | sort -V | tail -1)" != "$max_glibc" ]]; then
      fail "needs GLIBC_$g, the target has glibc $max_glibc: $(readelf --dyn-syms -W "$f" | grep -oE '[A-Za-z0-9_]+@GLIBC_'"$g" | sort -u | tr '\n' ' ')"
    fi
  fi
done
