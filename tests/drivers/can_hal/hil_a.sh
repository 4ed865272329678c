#!/bin/sh
# HIL (a): the CAN HAL sends 200 Hz RawCommand + ArrayCommand on IFACE; can-utils candump
# (SCHED_FIFO, priority above the sender's, as UML needs) captures the bus; can_hil check
# decodes the capture and compares it to the commanded rotor speeds and tilt angles.
# Usage: hil_a.sh CAN_HIL_BINARY CONFIG [SECONDS] [IFACE]   (run it via tools/vcan-run)
set -u
B=$1; CFG=$2; SECS=${3:-5}; IF=${4:-vcan0}
command -v candump >/dev/null || { echo "hil_a: candump missing (apt-get install can-utils)"; exit 1; }
# Capture into a tmpfs: under UML a write to the hostfs root costs a host syscall round trip.
LOGDIR=/tmp; [ -d /dev/shm ] && [ -w /dev/shm ] && LOGDIR=/dev/shm
LOG=$(mktemp "$LOGDIR/hil_a.XXXXXX.log")
trap 'rm -f "$LOG"' EXIT
chrt -f 60 candump -L "$IF" > "$LOG" 2>/dev/null &
CPID=$!
sleep 0.5
OUT=$(chrt -f 50 "$B" send "$CFG" "$IF" "$SECS" 50)
SRC=$?
echo "sender: $OUT"
sleep 0.5
kill "$CPID"; wait "$CPID" 2>/dev/null
TICKS=$(echo "$OUT" | sed -n 's/.*ticks=\([0-9]*\).*/\1/p')
[ -n "$TICKS" ] || { echo "hil_a: sender failed (exit $SRC)"; exit 1; }
echo "receiver: $(grep -c . "$LOG") frames captured by candump"
"$B" check "$CFG" "$LOG" "$TICKS"
CRC=$?
[ $SRC = 0 ] && [ $CRC = 0 ]
