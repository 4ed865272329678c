#!/bin/sh
# HIL closed loop over a real kernel CAN stack (issue 6 (b), and the controller side of (c)):
# app/can_plant_emulator stands on vcan0 as the 12 ESCs + 6 servos and the plant;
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
#   MODE flood      : from FAULT_AT s of flight until 3 s before the end, can-utils cangen floods
#                     the bus with random 29-bit frames (FLOOD_HZ, 500/s) and, over the first half
#                     of that window, with random frames under esc.Status's id from node 120
#                     (TARGET_HZ, 100/s; they pass omav_fc's receive filter; half the window so
#                     that a loaded host, which stretched them ×1.7, still ends them before
#                     omav_fc ends and every one is counted): rate kept, tracking kept (no failsafe, RMSE within
#                     FAULT_RMSE_TOL of omav_sim's), the garbage counted by the reassembler.
#   MODE malformed  : from FAULT_AT s of flight, canplayer injects ROUNDS rounds (0.4 s apart) of
#                     hand-made esc.Status transfers from node 120: a bad CRC, a toggle error, a
#                     missing end frame, a truncated payload; each is counted as such, tracking
#                     and rate kept, no failsafe.
#   MODE dds        : issue 13, the state over ROS 2 DDS: in one guest, the figure eight flown
#                     twice against the emulator, first with the UDP state packet (outputs in
#                     OUTDIR/fc_udp), then with the emulator publishing nav_msgs/Odometry
#                     (--state-out dds) and `omav_fc --state dds` (OUTDIR/fc); the DDS flight's
#                     RMSE within RMSE_TOL of the UDP flight's and of omav_sim's, rate kept, no
#                     failsafe, odometry accepted, no heap or locks on the RT threads.
#                     DDS inside the guest: CYCLONEDDS_URI = config/cyclonedds-loopback.xml
#                     (interface lo, which the guest's init raises; unicast to 127.0.0.1, no
#                     multicast); the guest's lo is its own kernel's, apart from the host's.
# Environment: HIL_NOISE (off: fly/flood/malformed zero sim.noise in both runs; on), SCENARIO (figure8), TELEM_HZ (5; health timeouts scaled to 3.5 periods),
# FAULT_AT (SECONDS/2), DOWN_S (0.25; CAN_HIL: the can_hil binary that flaps the link, default
# next to omav_fc's build folder), RMSE_TOL (0.20), STATE_PORT (47811); FC_WRAP / EMU_WRAP: a
# command prefix for omav_fc / the emulator inside the guest (e.g. "strace -c -f -o FILE");
# FLOOD_HZ (500), TARGET_HZ (100), ROUNDS (10), FAULT_RMSE_TOL (0.5), OMAV_CAN (the omav_can
# binary, default next to omav_fc's build folder; malformed builds its frames with it).
# dds only: DDS_PRIO (84: SCHED_FIFO of Cyclone's threads DDS_THREADS, default "recv dq.builtins"),
# DDS_POLL_HZ (200), DDS_OUT_HZ (10), DDS_LEAD_US (1000: the emulator's --lead-us in the DDS flight),
# DDS_HANDOVER (listener: dds.odometry_handover in the guest; io_thread for the io thread's waitset).
set -u
MODE=$1; FC=$2; EMU=$3; SIM=$4; CFG0=$5; SECS=${6:-15}
OUT=${7:-$(mktemp -d /tmp/hil_closed_loop.XXXXXX)}
SCENARIO=${SCENARIO:-figure8}
TELEM_HZ=${TELEM_HZ:-5}
FAULT_AT=${FAULT_AT:-$(echo "$SECS" | awk '{print $1/2}')}
DOWN_S=${DOWN_S:-0.25}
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
  # One flight: the emulator (state out as $1: udp|dds) against omav_fc (--state hal|dds);
  # outputs fc$2, fc$2.txt, emulator$2.txt. Sets FRC.
  fly_pair() {
    if [ "$1" = dds ]; then EMU_STATE="--state-out dds --lead-us ${DDS_LEAD_US:-1000}"; FC_STATE="--state dds"
    else EMU_STATE=""; FC_STATE=""; fi
    # The emulator receives at a priority above omav_fc's sending allocation thread (80).
    chrt -f "${EMU_PRIO:-85}" ${EMU_WRAP:-} "$EMU" --config "$CFG" --iface vcan0 --state-port "$PORT" --scenario "$SCENARIO" \
      --wait-for-arm --duration "$(echo "$SECS" | awk '{print $1+10}')" --telemetry-hz "$TELEM_HZ" $EXTRA $EMU_STATE \
      > "$OUT/emulator$2.txt" 2>&1 &
    EPID=$!
    # DDS: the emulator's writer and omav_fc's reader find each other during omav_fc's start-up
    # (unicast SPDP on lo); omav_fc arms only once a valid state arrived.
    sleep 0.3
    ${FC_WRAP:-} "$FC" --arm auto --hal can --iface vcan0 --state-port "$PORT" --config "$CFG" --scenario "$SCENARIO" \
      --duration "$SECS" --out "$OUT/fc$2" $FC_STATE > "$OUT/fc$2.txt" 2>&1
    FRC=$?
    kill "$EPID" 2>/dev/null; wait "$EPID" 2>/dev/null
  }
  if [ "$MODE" = dds ]; then
    # Cyclone's receive and discovery-delivery threads at SCHED_FIFO DDS_PRIO (default 84: above
    # omav_fc's RT threads, below the emulator's 85, as the guest kernel's network path is): in
    # the one-CPU guest the SCHED_FIFO flight threads otherwise leave them too little time.
    # Measured: SCHED_OTHER 16 of 1118 samples received (11 older than 100 ms); FIFO 70: 14-25 %
    # received; FIFO 84: >= 90 % accepted, the whole flight flown (docs/ros2-wire.md).
    T=""
    # One receive thread ("recv"; Cyclone 0.10 cannot configure its recvUC/recvMC threads).
    for n in ${DDS_THREADS:-recv dq.builtins}; do
      T="$T<Thread name=\"$n\"><Scheduling><Class>realtime</Class><Priority>${DDS_PRIO:-84}</Priority></Scheduling></Thread>"
    done
    export CYCLONEDDS_URI="file://$ROOT/config/cyclonedds-loopback.xml,<Threads>$T</Threads><Internal><MultipleReceiveThreads>false</MultipleReceiveThreads></Internal>"
    ip -o link show lo > "$OUT/guest_lo.txt" 2>&1
    fly_pair udp _udp
    URC=$FRC
    fly_pair dds ""
    echo "fc_end_at=$(cut -d' ' -f1 /proc/uptime)" > "$OUT/fc_end.txt"
    echo "omav_fc exit udp $URC dds $FRC"
    [ "$URC" = 0 ] || exit "$URC"
    exit $FRC
  fi
  # The emulator receives at a priority above omav_fc's sending allocation thread (80).
  chrt -f "${EMU_PRIO:-85}" ${EMU_WRAP:-} "$EMU" --config "$CFG" --iface vcan0 --state-port "$PORT" --scenario "$SCENARIO" \
    --wait-for-arm --duration "$(echo "$SECS" | awk '{print $1+10}')" --telemetry-hz "$TELEM_HZ" $EXTRA \
    > "$OUT/emulator.txt" 2>&1 &
  EPID=$!
  sleep 0.3
  # omav_fc arms ~0.3-1 s after start; faults are timed from its "armed" line.
  wait_armed() { while ! grep -q "armed and tracking" "$OUT/fc.txt" 2>/dev/null; do sleep 0.05; done; }
  FPID=""
  if [ "$MODE" = link-flap ]; then
    # One process takes the link down and up (can_hil flap: ioctls around a nanosleep), so
    # the outage is DOWN_S even where starting `ip` takes 0.3-0.8 s (loaded UML guest).
    ( wait_armed
      sleep "$FAULT_AT"; echo "flap: at $(cut -d' ' -f1 /proc/uptime)"; "$CAN_HIL" flap vcan0 "$DOWN_S"
      echo "flap: rc=$? end_at=$(cut -d' ' -f1 /proc/uptime)" ) > "$OUT/flap.txt" 2>&1 &
    FPID=$!
  elif [ "$MODE" = flood ]; then
    ( wait_armed; sleep "$FAULT_AT"
      st=/sys/class/net/vcan0/statistics/tx_packets; tx0=$(cat $st)
      # Random 29-bit frames for FLOOD_S s at FLOOD_HZ (bursts of 5: under UML each nanosleep
      # costs a host round trip, and one per frame would slow cangen below its rate), and
      # exactly TARGET_N random frames under esc.Status's id (bursts of 5). SCHED_FIFO 55 (as
      # in hil_a.sh): below omav_fc's and the emulator's threads. -p 10: on ENOBUFS wait for
      # room instead of losing the frame.
      chrt -f 55 timeout "$FLOOD_S" cangen vcan0 -e -L 8 -g "$FLOOD_GAP_MS" -c 5 -p 10 & G1=$!
      chrt -f 55 cangen vcan0 -e -I 10040A78 -D r -L r -g "$TARGET_GAP_MS" -c 5 -n "$TARGET_N" -p 10 & G2=$!
      wait $G1; r1=$?; wait $G2; r2=$?
      # The end time and the bus counter by shell built-ins: a fork+exec costs 50-100 ms in a
      # guest on a loaded host, and the summary must not arrive after omav_fc's end.
      read -r end_at _ < /proc/uptime; read -r tx1 < $st
      echo "flood: random_s=$FLOOD_S random_hz=$FLOOD_HZ random_rc=$r1 targeted_n=$TARGET_N targeted_rc=$r2 bus_tx_delta=$(( tx1 - tx0 )) end_at=$end_at"
    ) > "$OUT/fault.txt" 2>&1 &
    FPID=$!
  elif [ "$MODE" = malformed ]; then
    ( wait_armed; sleep "$FAULT_AT"
      canplayer -I "$OUT/inject.log"; rc=$?; read -r end_at _ < /proc/uptime; echo "malformed: canplayer_rc=$rc end_at=$end_at"
    ) > "$OUT/fault.txt" 2>&1 &
    FPID=$!
  fi
  ${FC_WRAP:-} "$FC" --arm auto --hal can --iface vcan0 --state-port "$PORT" --config "$CFG" --scenario "$SCENARIO" \
    --duration "$SECS" --out "$OUT/fc" > "$OUT/fc.txt" 2>&1
  FRC=$?
  echo "fc_end_at=$(cut -d' ' -f1 /proc/uptime)" > "$OUT/fc_end.txt"
  kill "$EPID" 2>/dev/null; wait "$EPID" 2>/dev/null
  # An injector still running now (omav_fc ended early or never armed) is stopped: its
  # missing summary line fails the checks. One that has just ended gets up to 5 s to write its
  # summary (under host load the guest's shell is slow; its end_at says when it really ended,
  # and the checks compare that with omav_fc's end).
  if [ -n "$FPID" ]; then
    i=0; while kill -0 "$FPID" 2>/dev/null && [ ! -s "$OUT/fault.txt" ] && [ ! -s "$OUT/flap.txt" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    kill "$FPID" 2>/dev/null; wait "$FPID"
  fi
  echo "omav_fc exit $FRC"
  exit $FRC
fi

# ---- host side ------------------------------------------------------------------------------
# Nothing from an earlier run may be checked: the outputs are removed first.
rm -rf "$OUT/fc" "$OUT/sim" "$OUT/fc_end.txt" "$OUT/fc.txt" "$OUT/emulator.txt" "$OUT/sim.txt" "$OUT/fault.txt" "$OUT/flap.txt" \
       "$OUT/inject.log" "$OUT/inject.txt" "$OUT/fc_udp" "$OUT/fc_udp.txt" "$OUT/emulator_udp.txt" "$OUT/guest_lo.txt"
CFG="$OUT/omav.yaml"
TIMEOUT_S=$(echo "$TELEM_HZ" | awk '{print 3.5/$1}')
# The guest's host-side stalls: the User-Mode Linux guest is one host process, and on the
# shared 2-core host it is sometimes not scheduled for 30-40 ms (both omav_fc threads show the
# same wake latency then); with the shipped 3 periods (30 ms) a single such stall enters the
# state_stale failsafe. The HIL config copy allows STALE_PERIODS (default 15 = 150 ms, as
# nmpc_bad_cycles allows for the VM's core freezes); the failsafe itself is unit-tested.
STALE_PERIODS=${STALE_PERIODS:-15}
sed -e "s/^\(    esc_timeout_s:\).*/\1 $TIMEOUT_S/" -e "s/^\(    servo_timeout_s:\).*/\1 $TIMEOUT_S/" \
    -e "s/^\(    stale_state_periods:\) *[0-9]*/\1 $STALE_PERIODS/" "$CFG0" > "$CFG"
grep -q "^    stale_state_periods: $STALE_PERIODS" "$CFG" || { echo "FAIL: stale_state_periods not set in $CFG"; exit 1; }
# dds: the guest's one CPU is shared by omav_fc's SCHED_FIFO threads, the emulator and
# Cyclone's threads, and every syscall is a host round trip under UML: the DDS io thread's idle
# poll is lowered to DDS_POLL_HZ (200; it still wakes on each odometry sample through its
# waitset) and every output topic to DDS_OUT_HZ (10). Measured with the shipped 1000 / 50 Hz:
# omav_fc's SCHED_OTHER main thread starved for ~9 s after start-up, arming refused.
if [ "$MODE" = dds ]; then
  awk -v poll="${DDS_POLL_HZ:-200}" -v out="${DDS_OUT_HZ:-10}" -v handover="${DDS_HANDOVER:-listener}" '
       /^dds:/ {d=1; print; next} d && /^[^ #]/ {d=0; r=0}
       d && /^  poll_rate_hz:/ {sub(/:.*/, ": " poll)} d && /^  rates_hz:/ {r=1; print; next}
       d && /^  odometry_handover:/ {sub(/:.*/, ": " handover)}
       d && r && /^    [a-z_]+:/ {sub(/:.*/, ": " out)} {print}' "$CFG" > "$CFG.tmp" && mv "$CFG.tmp" "$CFG"
  grep -q "^  poll_rate_hz: ${DDS_POLL_HZ:-200}$" "$CFG" || { echo "FAIL: dds.poll_rate_hz not set in $CFG"; exit 1; }
  grep -q "^  odometry_handover: ${DDS_HANDOVER:-listener}$" "$CFG" || { echo "FAIL: dds.odometry_handover not set in $CFG"; exit 1; }
fi
# fly: sensor noise off (sim.noise) in both runs. omav_fc --hal can logs the received state
# samples (it has no truth) while omav_sim logs the truth, so with the configured noise
# (2 mm/axis) omav_fc's position RMSE would carry ~3.5 mm of noise on top of omav_sim's ~4 mm.
case $MODE in fly|flood|malformed|dds) TRACK=1 ;; *) TRACK=0 ;; esac
if [ $TRACK = 1 ] && [ "${HIL_NOISE:-off}" = off ]; then
  awk '/^  noise:/ {n=1; print; next} n && /^(  [^ ]|[^ ])/ {n=0}
       n { sub(/:.*/, ": 0.0") } { print }' "$CFG" > "$CFG.tmp" && mv "$CFG.tmp" "$CFG"
fi
FLOOD_HZ=${FLOOD_HZ:-500}; TARGET_HZ=${TARGET_HZ:-100}; ROUNDS=${ROUNDS:-10}
# The flood runs from FAULT_AT s of flight until 3 s before the end.
FLOOD_S=$(echo "$SECS $FAULT_AT" | awk '{d = $1 - $2 - 3; print (d < 1 ? 1 : d)}')
FLOOD_GAP_MS=$(echo "$FLOOD_HZ" | awk '{print 5000/$1}'); TARGET_GAP_MS=$(echo "$TARGET_HZ" | awk '{print 5000/$1}')
# The targeted frames over the first half of the flood window (see MODE flood above).
TARGET_N=$(echo "$FLOOD_S $TARGET_HZ" | awk '{printf "%d", $1*$2/2}')
CAN_HIL=${CAN_HIL:-$(dirname "$FC")/../../tests/can_hil}
export CFG FLOOD_S FLOOD_HZ FLOOD_GAP_MS TARGET_GAP_MS TARGET_N CAN_HIL

if [ "$MODE" = malformed ]; then
  # Hand-made faulty esc.Status transfers from node 120 (not an ESC node; esc index 3), built
  # from a valid 3-frame transfer of `omav_can encode` and broken by hand, in canplayer's
  # (candump -L) format: per round, 10 ms apart, 0.4 s between rounds:
  #   bad CRC     : the first frame's CRC low byte inverted       -> crc_errors      +1
  #   toggle error: the second frame's toggle bit cleared          -> toggle_errors   +1
  #                 (its third frame then has no transfer)          -> missed_start    +1
  #   missing end : the first two frames only, then a new start     -> interrupted     +1
  #   truncated   : a single-frame esc.Status of 2 payload bytes    -> telemetry malformed +1
  CANTOOL=${OMAV_CAN:-$(dirname "$FC")/../omav_can/omav_can}
  HEX='function hex(h,  v, i) { v = 0; for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789ABCDEF", toupper(substr(h, i, 1))) - 1; return v } '

  : > "$OUT/inject.log"
  r=0
  while [ $r -lt "$ROUNDS" ]; do
    for k in 0 1 2 3; do
      tid=$(( (4 * r + k) % 32 ))
      "$CANTOOL" encode esc-status --node 120 --tid $tid error_count=0 voltage=16 current=1 temperature=300 \
        rpm=1000 power=50 index=3 > "$OUT/xfer.$k" || { echo "FAIL: $CANTOOL encode"; exit 1; }
      [ "$(wc -l < "$OUT/xfer.$k")" = 3 ] || { echo "FAIL: esc.Status is not 3 frames"; cat "$OUT/xfer.$k"; exit 1; }
    done
    t=$(echo "$r" | awk '{printf "%.3f", 100 + 0.4 * $1}')
    {
      sed -n 1p "$OUT/xfer.0" | awk -F'#' "$HEX"'{printf "%s#%02X%s\n", $1, 255 - hex(substr($2, 1, 2)), substr($2, 3)}'
      sed -n 2,3p "$OUT/xfer.0"
      sed -n 1p "$OUT/xfer.1"
      sed -n 2p "$OUT/xfer.1" | awk -F'#' "$HEX"'{t = hex(substr($2, 15, 2)); if (int(t / 32) % 2 == 1) t -= 32
                                               printf "%s#%s%02X\n", $1, substr($2, 1, 14), t}'
      sed -n 3p "$OUT/xfer.1"
      sed -n 1,2p "$OUT/xfer.2"
      tid=$(( (4 * r + 3) % 32 )); printf '10040A78#0102%02X\n' $(( 0xC0 + tid ))
    } | awk -v t0="$t" '{printf "(%.6f) vcan0 %s\n", t0 + 0.01 * (NR - 1), $0}' >> "$OUT/inject.log"
    r=$((r + 1))
  done
  rm -f "$OUT"/xfer.*
  echo "rounds=$ROUNDS" > "$OUT/inject.txt"
fi

if [ $TRACK = 1 ]; then
  "$SIM" --config "$CFG" --scenario "$SCENARIO" --duration "$SECS" --out "$OUT/sim" > "$OUT/sim.txt" 2>&1 ||
    { echo "FAIL: omav_sim"; cat "$OUT/sim.txt"; exit 1; }
fi
HIL_CL_GUEST=1 "$ROOT/tools/vcan-run" sh "$0" "$MODE" "$FC" "$EMU" "$SIM" "$CFG0" "$SECS" "$OUT"
VRC=$?
[ -f "$OUT/fc_udp.txt" ] && { echo "---- omav_fc (UDP state)"; cat "$OUT/fc_udp.txt"; echo "---- emulator (UDP state)"; cat "$OUT/emulator_udp.txt"; }
echo "---- omav_fc"; cat "$OUT/fc.txt"
echo "---- emulator"; cat "$OUT/emulator.txt"
[ -f "$OUT/flap.txt" ] && { echo "---- flap"; cat "$OUT/flap.txt"; }
echo "---- checks ($OUT)"
exec python3 "$HERE/hil_closed_loop_check.py" "$MODE" "$OUT" "$SECS" "$RMSE_TOL" "$FAULT_AT" "$VRC"
