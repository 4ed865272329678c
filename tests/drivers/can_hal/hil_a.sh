#!/bin/sh
# HIL (a): the CAN HAL sends 200 Hz RawCommand + ArrayCommand on IFACE; can-utils candump
# (SCHED_FIFO, priority above the sender's, as UML needs) captures the bus; can_hil check
# decodes the capture and compares it to the commanded rotor speeds and tilt angles.
# With FLOOD=1, can-utils cangen floods the bus with random extended frames (500/s)
# meanwhile: our transfers must still all arrive intact; the foreign frames are counted.
# Usage: [FLOOD=1] hil_a.sh CAN_HIL_BINARY CONFIG [SECONDS] [IFACE]   (via tools/vcan-run)
set -u
B=$1; CFG=$2; SECS=${3:-5}; IF=${4:-vcan0}
command -v candump >/dev/null || { echo "hil_a: candump missing (apt-get install can-utils)"; exit 1; }
# Capture into a tmpfs: under UML a write to the hostfs root costs a host syscall round trip.
LOGDIR=/tmp; [ -d /dev/shm ] && [ -w /dev/shm ] && LOGDIR=/dev/shm
LOG=$(mktemp "$LOGDIR/hil_a.XXXXXX.log")
trap 'rm -f "$LOG"' EXIT
chrt -f 60 candump -L -r 4194304 "$IF" > "$LOG" 2>/dev/null &   # 4 MiB socket buffer
CPID=$!
GPID=""
if [ "${FLOOD:-0}" = 1 ]; then
  chrt -f 55 cangen "$IF" -e -g 2 -L 8 &   # random 29-bit ids/data, 500 frames/s, above the sender
  GPID=$!
fi
sleep 0.5
OUT=$(chrt -f 50 "$B" send "$CFG" "$IF" "$SECS" 50)
SRC=$?
echo "sender: $OUT"
[ -n "$GPID" ] && kill "$GPID"
# Let candump drain its socket buffer: stop once the capture has not grown for 1 s (max 20 s).
prev=-1; same=0; n=0
while [ $same -lt 5 ] && [ $n -lt 100 ]; do
  sleep 0.2; n=$((n + 1))
  cur=$(wc -l < "$LOG")
  if [ "$cur" = "$prev" ]; then same=$((same + 1)); else same=0; fi
  prev=$cur
done
kill "$CPID"; wait "$CPID" 2>/dev/null
TICKS=$(echo "$OUT" | sed -n 's/.*ticks=\([0-9]*\).*/\1/p')
[ -n "$TICKS" ] || { echo "hil_a: sender failed (exit $SRC)"; exit 1; }
echo "receiver: $(grep -c . "$LOG") frames captured by candump"
if [ "${FLOOD:-0}" = 1 ]; then "$B" check "$CFG" "$LOG" "$TICKS" flood; else "$B" check "$CFG" "$LOG" "$TICKS"; fi
CRC=$?
[ $SRC = 0 ] && [ $CRC = 0 ]
