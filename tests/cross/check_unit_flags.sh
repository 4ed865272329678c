#!/usr/bin/env bash
# check_unit_flags.sh UNIT_FILE CMD...
# The shipped systemd unit must be consistent with omav_fc: every --flag on its ExecStart
# line and in its default OMAV_FC_ARGS must be one that `CMD --help` lists, and the --hal
# value must be one of the values --help allows ({a,b}). CMD is omav_fc, possibly prefixed by
# an emulator. Prints the checked command line.
set -euo pipefail
unit="$1"; shift
exec_line=$(sed -n 's/^ExecStart=//p' "$unit")
[[ -n "$exec_line" ]] || { echo "FAIL: no ExecStart in $unit" >&2; exit 1; }
args=$(sed -n 's/^Environment="\{0,1\}OMAV_FC_ARGS=\([^"]*\)"\{0,1\}$/\1/p' "$unit")
cmdline="${exec_line//\$OMAV_FC_ARGS/$args}"
echo "unit runs: $cmdline"
help=$("$@" --help)
read -r -a words <<<"$cmdline"
[[ "$(basename "${words[0]}")" == omav_fc ]] || { echo "FAIL: ExecStart runs ${words[0]}, not omav_fc" >&2; exit 1; }
for ((i = 1; i < ${#words[@]}; ++i)); do
  w="${words[$i]}"
  [[ "$w" == --* ]] || continue
  grep -Eq -- "(^|[[ ,])${w}([ =,:]|$)" <<<"$help" || { echo "FAIL: omav_fc --help has no $w" >&2; exit 1; }
  if [[ "$w" == --hal ]]; then
    v="${words[$((i + 1))]}"
    allowed=$(grep -E -- "--hal" <<<"$help" | grep -oE '\{[^}]*\}' | head -1)
    [[ -n "$allowed" ]] || { echo "FAIL: --help does not list the --hal values" >&2; exit 1; }
    [[ ",${allowed:1:-1}," == *",$v,"* ]] || { echo "FAIL: --hal $v not in $allowed" >&2; exit 1; }
    echo "--hal $v is one of $allowed"
  fi
done
echo "OK: $unit is consistent with omav_fc --help"
