#!/bin/sh
# omav_can monitor on a live interface (via tools/vcan-run): transfers sent with cansend are
# decoded live and counted per subject; a corrupted transfer is reported as an error.
# Usage: omav_can_monitor_hil.sh OMAV_CAN [IFACE]
set -u
B=$1; IF=${2:-vcan0}
OUT=$(mktemp); trap 'rm -f "$OUT"' EXIT
# Frames come from one cansend process each (slow under UML): allow 5 s per transfer.
"$B" monitor "$IF" --timeout-ms 5000 > "$OUT" 2>&1 &
M=$!
sleep 1
for tid in 0 1 2 3 4; do
  "$B" encode esc-status --node 21 --tid $tid index=3 rpm=4200 | while read -r f; do cansend "$IF" "$f"; done
done
"$B" encode node-status --node 42 --tid 1 9 ok operational 0 | while read -r f; do cansend "$IF" "$f"; done
cansend "$IF" 10040A15#43B503000000009F   # first frame of a transfer ...
cansend "$IF" 10040A15#4C0041B05C18FC3F
cansend "$IF" 10040A15#D91D5F             # ... whose last frame is corrupted: CRC error
sleep 1.5   # at least one rates line after the last transfer
kill -TERM $M
wait $M
echo "monitor exit: $?"
cat "$OUT"
fail=0
[ "$(grep -c '^esc-status node=21 .* rpm=4200 power=0 index=3' "$OUT")" = 5 ] || { echo "FAIL: 5 esc-status transfers"; fail=1; }
grep -q '^node-status node=42 prio=16 tid=1 uptime=9 health=ok' "$OUT" || { echo "FAIL: node-status"; fail=1; }
grep -q '^error: crc_error id=10040A15' "$OUT" || { echo "FAIL: crc error report"; fail=1; }
grep -q '^rates:.* esc-status@21=' "$OUT" || { echo "FAIL: per-subject rates"; fail=1; }
exit $fail
