#!/bin/sh
# omav_can encode/decode round trips through the binary. Expected frames are the
# hand-derived golden frames of tests/drivers/dronecan/golden_frames_test.cpp.
# Usage: omav_can_cli_test.sh /path/to/omav_can
set -u
B=$1
fail=0
check() {  # name expected actual
  if [ "$2" != "$3" ]; then
    echo "FAIL $1"; echo " expected: $2"; echo " actual:   $3"; fail=1
  else
    echo "ok   $1"
  fi
}

out=$("$B" encode esc-raw --node 10 --priority 4 --tid 7 0 1 -1 8191 -8192 100 200 300 400 500 1000 4096 | tr '\n' ' ')
check esc-raw-golden "0404060A#63100000040FFF87 0404060A#FFDF0081900C8027 0404060A#0B019007D01E8007 0404060A#C01067 " "$out"

out=$("$B" encode actuator-array --node 10 --priority 5 0:position:0 1:position:0.5 2:1:-0.5 3:position:1 4:position:-1.5 5:position:0.25 | tr '\n' ' ')
check actuator-array-golden "0503F20A#7C47000100000180 0503F20A#010038020100B820 0503F20A#0301003C04010000 0503F20A#BE0501003460 " "$out"

out=$("$B" encode esc-status --node 20 --tid 31 error_count=3 voltage=16 current=2.5 temperature=300 rpm=-1000 power=50 index=7 | tr '\n' ' ')
check esc-status-golden "10040A14#43B503000000009F 10040A14#4C0041B05C18FC3F 10040A14#D91C5F " "$out"

out=$("$B" encode actuator-status --node 30 --tid 1 id=3 position=0.5 force=-2 speed=1 power=127 | tr '\n' ' ')
check actuator-status-golden "1003F31E#4EAC03003800C081 1003F31E#003C7F61 " "$out"

out=$("$B" encode node-status --node 42 --priority 24 --tid 5 258 warning maintenance 43981)
# sub_mode 0 here (the gtest golden uses 3): 01 010 000 = 0x50
check node-status-golden "1801552A#0201000050CDABC5" "$out"

# Round trips: encode | decode prints the values back.
out=$("$B" encode esc-raw --node 10 --priority 4 --tid 7 0 1 -1 8191 -8192 100 200 300 400 500 1000 4096 | "$B" decode 2>/dev/null)
check esc-raw-roundtrip "esc-raw node=10 prio=4 tid=7 n=12 cmd=0,1,-1,8191,-8192,100,200,300,400,500,1000,4096" "$out"
out=$("$B" encode actuator-array --node 3 --tid 9 0:position:0.125 5:speed:-3 7:pwm:1500 | "$B" decode 2>/dev/null)
check actuator-array-roundtrip "actuator-array node=3 prio=16 tid=9 n=3 cmds=0:position:0.125,5:speed:-3,7:pwm:1500" "$out"
out=$("$B" encode node-status --node 42 --tid 2 7 ok operational 0 | "$B" decode 2>/dev/null)
check node-status-roundtrip "node-status node=42 prio=16 tid=2 uptime=7 health=ok mode=operational sub_mode=0 vendor=0" "$out"
out=$("$B" encode esc-status --node 21 index=11 rpm=4200 voltage=15.5 | "$B" decode 2>/dev/null)
check esc-status-roundtrip "esc-status node=21 prio=16 tid=0 error_count=0 voltage=15.5 current=0 temperature=0 rpm=4200 power=0 index=11" "$out"
out=$("$B" encode actuator-status --node 30 id=2 position=-0.75 | "$B" decode 2>/dev/null)
check actuator-status-roundtrip "actuator-status node=30 prio=16 tid=0 id=2 position=-0.75 force=0 speed=0 power=127" "$out"

# candump -L log lines (with timestamps and interface) decode the same.
out=$(printf '(1700000000.000100) vcan0 10040A14#43B503000000009F\n(1700000000.000200) vcan0 10040A14#4C0041B05C18FC3F\n(1700000000.000300) vcan0 10040A14#D91C5F\n' | "$B" decode 2>/dev/null)
check candump-log "esc-status node=20 prio=16 tid=31 error_count=3 voltage=16 current=2.5 temperature=300 rpm=-1000 power=50 index=7" "$out"

# Errors are reported, not crashed on: corrupted byte -> CRC error; swapped frames -> toggle;
# truncated frame -> malformed; garbage line -> unparsed.
out=$(printf '10040A14#43B503000000009F\n10040A14#4C0041B05C18FC3F\n10040A14#D91D5F\n' | "$B" decode 2>/dev/null)
check crc-error "error: crc_error id=10040A14" "$out"
out=$(printf '10040A14#43B503000000009F\n10040A14#D91C5F\n' | "$B" decode 2>/dev/null)
check toggle-error "error: toggle_error id=10040A14" "$out"
out=$(printf '10040A14#43B503000000009F\n10040A14#4C0041B03F\n' | "$B" decode 2>/dev/null)
check malformed "error: malformed_frame id=10040A14" "$out"
out=$(printf 'hello\n123#00\n' | "$B" decode 2>/dev/null | cut -c1-14 | tr '\n' ' ')
check unparsed "error: line 1: error: line 2: " "$out"

# Bad arguments: clear message, exit code 2.
"$B" encode esc-raw 9000 >/dev/null 2>&1; check bad-value-exit 2 $?
"$B" encode bogus 1 >/dev/null 2>&1; check bad-type-exit 2 $?
msg=$("$B" encode esc-status volts=3 2>&1 >/dev/null)
case "$msg" in *"unknown field 'volts'"*) echo "ok   bad-field-message";; *) echo "FAIL bad-field-message: $msg"; fail=1;; esac
exit $fail
