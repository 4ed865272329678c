#!/bin/sh
# HIL closed loop over a real kernel CAN stack (issue 6 (b), and the controller side of (c)):
# sim_hal/programs/can_plant_emulator stands on vcan0 as the 12 ESCs + 6 servos and the plant;
# `omav_fc --hal can` flies the scenario against it (DroneCAN commands out, esc/actuator
# Status back on the bus, state over loopback UDP). Run on the host; the flight itself runs
# through tools/vcan-run (host vcan or a User-Mode Linux guest).
#
# Usage: hil_closed_loop.sh MODE OMAV_FC EMULATOR OMAV_SIM CONFIG [SECONDS] [OUTDIR]
#   MODE fly        : figure eight; omav_fc's position RMSE (metrics.json, from the received
#                     state samples) within RMSE_TOL (default 0.20 = 20 %) of omav_sim's for the
#                     same scenario and duration; controller rate kept; no failsafe.
#   MODE esc-silent : ESC slot 3 stops reporting at FAULT_AT s of flight: the telemetry
#                     health fault must enter the failsafe (reason actuator) and be recorded.
#   MODE link-flap  : vcan0 down for DOWN_S s at FAULT_AT s of flight, then up: the allocation
#                     loop keeps its rate, the send errors and the link-down event are counted,
#                     the socket reopens, commands reach the emulator again after the flap.
# Environment: HIL_NOISE (off: fly zeroes sim.noise in both runs; on), SCENARIO (figure8), TELEM_HZ (5; health timeouts scaled to 3.5 periods),
# FAULT_AT (SECONDS/2), DOWN_S (0.3), RMSE_TOL (0.20), STATE_PORT (47811); FC_WRAP / EMU_WRAP: a
# command prefix for omav_fc / the emulator inside the guest (e.g. "strace -c -f -o FILE").
set -u
MODE=$1; FC=$2; EMU=$3; SIM=$4; CFG0=$5; SECS=${6:-15}
OUT=${7:-$(mktemp -d /tmp/hil_closed_loop.XXXXXX)}
SCENARIO=${SCENARIO:-figure8}
TELEM_HZ=${TELEM_HZ:-5}
FAULT_AT=${FAULT_AT:-$(echo "$SECS" | awk '{print $1/2}')}
DOWN_S=${DOWN_S:-0.3}
RMSE_TOL=${RMSE_TOL:-0.20}
PORT=${STATE_PORT:-47811}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
mkdir -p "$OUT"

# ---- guest side: emulator + omav_fc against each other on vcan0 -----------------------------
if [ "${HIL_CL_GUEST:-}" = 1 ]; then
  if [ "${OMAV_VCAN_GUEST:-}" = 1 ]; then for p in $(pgrep ksoftirqd); do chrt -f -p 90 "$p"; done; fi
  EXTRA=""
  [ "$MODE" = esc-silent ] && EXTRA="--silent-esc 3 --fault-at $FAULT_AT"
  # The emulator receives at a priority above omav_fc's sending allocation thread (80).
  chrt -f "${EMU_PRIO:-85}" ${EMU_WRAP:-} "$EMU" --config "$CFG" --iface vcan0 --state-port "$PORT" --scenario "$SCENARIO" \
    --wait-for-arm --duration "$(echo "$SECS" | awk '{print $1+10}')" --telemetry-hz "$TELEM_HZ" $EXTRA \
    > "$OUT/emulator.txt" 2>&1 &
  EPID=$!
  sleep 0.3
  if [ "$MODE" = link-flap ]; then
    # omav_fc arms ~0.3-1 s after start; the flap is timed from its "armed" line.
    ( while ! grep -q "armed and tracking" "$OUT/fc.txt" 2>/dev/null; do sleep 0.05; done
      sleep "$FAULT_AT"; ip link set vcan0 down; echo "flap: down at $(cat /proc/uptime)"
      sleep "$DOWN_S"; ip link set vcan0 up; echo "flap: up at $(cat /proc/uptime)" ) > "$OUT/flap.txt" 2>&1 &
    FPID=$!
  fi
  ${FC_WRAP:-} "$FC" --hal can --iface vcan0 --state-port "$PORT" --config "$CFG" --scenario "$SCENARIO" \
    --duration "$SECS" --out "$OUT/fc" > "$OUT/fc.txt" 2>&1
  FRC=$?
  kill "$EPID" 2>/dev/null; wait "$EPID" 2>/dev/null
  [ "$MODE" = link-flap ] && wait "$FPID"
  echo "omav_fc exit $FRC"
  exit $FRC
fi

# ---- host side ------------------------------------------------------------------------------
CFG="$OUT/omav.yaml"
TIMEOUT_S=$(echo "$TELEM_HZ" | awk '{print 3.5/$1}')
sed -e "s/^\(    esc_timeout_s:\).*/\1 $TIMEOUT_S/" -e "s/^\(    servo_timeout_s:\).*/\1 $TIMEOUT_S/" "$CFG0" > "$CFG"
# fly: sensor noise off (sim.noise) in both runs. omav_fc --hal can logs the received state
# samples (it has no truth) while omav_sim logs the truth, so with the configured noise
# (2 mm/axis) omav_fc's position RMSE would carry ~3.5 mm of noise on top of omav_sim's ~4 mm.
if [ "$MODE" = fly ] && [ "${HIL_NOISE:-off}" = off ]; then
  awk '/^  noise:/ {n=1; print; next} n && /^(  [^ ]|[^ ])/ {n=0}
       n { sub(/:.*/, ": 0.0") } { print }' "$CFG" > "$CFG.tmp" && mv "$CFG.tmp" "$CFG"
fi
export CFG

if [ "$MODE" = fly ]; then
  "$SIM" --config "$CFG" --scenario "$SCENARIO" --duration "$SECS" --out "$OUT/sim" > "$OUT/sim.txt" 2>&1 ||
    { echo "FAIL: omav_sim"; cat "$OUT/sim.txt"; exit 1; }
fi
HIL_CL_GUEST=1 "$ROOT/tools/vcan-run" sh "$0" "$MODE" "$FC" "$EMU" "$SIM" "$CFG0" "$SECS" "$OUT"
VRC=$?
echo "---- omav_fc"; cat "$OUT/fc.txt"
echo "---- emulator"; cat "$OUT/emulator.txt"
[ -f "$OUT/flap.txt" ] && { echo "---- flap"; cat "$OUT/flap.txt"; }
echo "---- checks ($OUT)"
exec python3 "$HERE/hil_closed_loop_check.py" "$MODE" "$OUT" "$SECS" "$RMSE_TOL" "$FAULT_AT" "$VRC"
