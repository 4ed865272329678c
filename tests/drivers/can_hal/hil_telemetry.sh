#!/bin/sh
# HIL telemetry loop + ESC-silence fault (issue 6 (b)/(c) building blocks, without omav_fc):
# can_plant_emulator answers the CAN HAL's 200 Hz commands with esc/actuator Status; the HAL's
# health must stay OK and track the tilts; then one ESC goes silent and exactly that fault
# must be reported (and surface as HAL write errors).
# Usage: hil_telemetry.sh CAN_HIL EMULATOR CONFIG [SECONDS] [IFACE]   (via tools/vcan-run)
set -u
HIL=$1; EMU=$2; CFG0=$3; SECS=${4:-6}; IF=${5:-vcan0}
# Under UML every frame costs a host round trip: telemetry at TELEM_HZ (default 10 Hz) with the
# health timeouts scaled to match (3.5 periods) keeps the single guest CPU below saturation.
TELEM_HZ=${TELEM_HZ:-10}
TIMEOUT_S=$(echo "$TELEM_HZ" | awk '{print 3.5/$1}')
CFG=$(mktemp /tmp/hil_telemetry.XXXXXX.yaml)
trap 'rm -f "$CFG"' EXIT
sed -e "s/^\(    esc_timeout_s:\).*/\1 $TIMEOUT_S/" -e "s/^\(    servo_timeout_s:\).*/\1 $TIMEOUT_S/" "$CFG0" > "$CFG"
FAULT_AT=$(echo "$SECS" | awk '{print $1/2}')
# Under UML, deferred network softirq work runs in ksoftirqd (SCHED_OTHER), which busy
# SCHED_FIFO threads starve once RT throttling is off: give it the top priority (guest only).
if [ "${OMAV_VCAN_GUEST:-}" = 1 ]; then for p in $(pgrep ksoftirqd); do chrt -f -p 90 "$p"; done; fi
rc=0
for mode in healthy silent; do
  if [ $mode = healthy ]; then EXTRA=""; ARGS=""; else EXTRA="--silent-esc 3 --fault-at $FAULT_AT"; ARGS="3 $FAULT_AT"; fi
  chrt -f "${EMU_PRIO:-70}" "$EMU" --config "$CFG" --iface "$IF" --duration $(echo "$SECS" | awk '{print $1+1.5}') \
    --telemetry-hz "$TELEM_HZ" $EXTRA > /dev/shm/emu.$$ 2>&1 &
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
