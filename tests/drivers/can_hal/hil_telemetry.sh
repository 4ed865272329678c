#!/bin/sh
# HIL telemetry loop + ESC-silence fault (issue 6 (b)/(c) building blocks, without omav_fc):
# can_plant_emulator answers the CAN HAL's 200 Hz commands with esc/actuator Status; the HAL's
# health must stay OK and track the tilts; then one ESC goes silent and exactly that fault
# must be reported (and surface as HAL write errors).
# Usage: hil_telemetry.sh CAN_HIL EMULATOR CONFIG [SECONDS] [IFACE]   (via tools/vcan-run)
set -u
HIL=$1; EMU=$2; CFG=$3; SECS=${4:-6}; IF=${5:-vcan0}
FAULT_AT=$(echo "$SECS" | awk '{print $1/2}')
rc=0
for mode in healthy silent; do
  if [ $mode = healthy ]; then EXTRA=""; ARGS=""; else EXTRA="--silent-esc 3 --fault-at $FAULT_AT"; ARGS="3 $FAULT_AT"; fi
  chrt -f 70 "$EMU" --config "$CFG" --iface "$IF" --duration $(echo "$SECS" | awk '{print $1+1.5}') \
    --telemetry-hz 25 $EXTRA > /dev/shm/emu.$$ 2>&1 &
  EPID=$!
  sleep 0.5
  chrt -f 50 "$HIL" loop "$CFG" "$IF" "$SECS" 50 $ARGS
  r=$?
  wait $EPID
  echo "[$mode] $(cat /dev/shm/emu.$$)"
  rm -f /dev/shm/emu.$$
  [ $r = 0 ] || rc=1
done
exit $rc
