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

# float16 golden frames (issue 15): libcanard's rule, round to nearest with ties away from zero,
# NaN -> 0x7FFF / 0xFFFF. A one-command ArrayCommand is a single frame: id 0x0503F20A (prio 5,
# type 1010 = 0x3F2, node 10), payload actuator_id 00, command_type 01, float16 little-endian
# (tail array: no length), tail byte C0 (start, end, toggle 0, tid 0). Derivations:
#   1.00048828125 = 1 + 2^-11: halfway 0x3C00 (1) .. 0x3C01: away -> 0x3C01 (to-even: 0x3C00)
#   -1.00048828125: the same magnitude, sign bit -> 0xBC01
#   2049: float16 ULP at 2^11 is 2: halfway 2048 (0x6800) .. 2050 (0x6801) -> 0x6801
#   2.98023223876953125e-08 = 2^-25: halfway 0 .. 2^-24 (0x0001) -> 0x0001 (to-even: 0x0000)
#   1.00146484375 = 1 + 3 * 2^-11: halfway 0x3C01 .. 0x3C02 -> 0x3C02 (both rules agree)
#   65488: float16 ULP at 2^15 is 32: halfway 65472 (0x7BFE) .. 65504 (0x7BFF) -> 0x7BFF
#          (to-even: 0x7BFE)
for case in "1.00048828125 0001013CC0" "-1.00048828125 000101BCC0" "2049 00010168C0" \
            "2.98023223876953125e-08 00010100C0" "1.00146484375 0001023CC0" "65488 0001FF7BC0"; do
  v=${case% *}; data=${case#* }
  out=$("$B" encode actuator-array --node 10 --priority 5 0:position:$v)
  check "float16-golden-$v" "0503F20A#$data" "$out"
done
# NaN (actuator.Status: "unknown fields should be set to NaN"): node 30, tid 1, id 3,
# position 0.5 (0x3800), force nan -> 0x7FFF, speed -nan -> 0xFFFF, power 127: payload
# 03 00 38 FF 7F FF FF 7F; 8 bytes, so two frames with the transfer CRC (CRC-16-CCITT-FALSE over
# signature 0x5E9BBA44FAF1EA04 LE + payload = 0x5FBA, computed with Python's binascii.crc_hqx):
# BA 5F 03 00 38 FF 7F | tail 81 (start, tid 1); FF FF 7F | tail 61 (end, toggle 1, tid 1).
out=$("$B" encode actuator-status --node 30 --tid 1 id=3 position=0.5 force=nan speed=-nan power=127 | tr '\n' ' ')
check float16-golden-nan "1003F31E#BA5F030038FF7F81 1003F31E#FFFF7F61 " "$out"
out=$("$B" encode actuator-status --node 30 --tid 1 id=3 position=0.5 force=nan speed=-nan power=127 | "$B" decode 2>/dev/null)
check float16-nan-roundtrip "actuator-status node=30 prio=16 tid=1 id=3 position=0.5 force=nan speed=-nan power=127" "$out"
out=$("$B" encode esc-status --node 20 voltage=65504 | head -n 1 | cut -c1-9)
check float16-max-accepted "10040A14#" "$out"

# float16 fields out of range: a clear error naming the field and the range, exit 2.
expect_error() {  # name expected-substring command...
  name=$1; want=$2; shift 2
  msg=$("$@" 2>&1 >/dev/null); rc=$?
  case "$msg" in
    *"$want"*) [ $rc = 2 ] && echo "ok   $name" || { echo "FAIL $name: exit $rc"; fail=1; } ;;
    *) echo "FAIL $name: '$msg' lacks '$want'"; fail=1 ;;
  esac
}
for v in 1e300 70000 65505 -65505 nan -nan inf -inf 1e999; do
  expect_error "float16-range-voltage-$v" "esc-status voltage: $v is outside a finite number in [-65504, 65504] (float16)" \
    "$B" encode esc-status voltage=$v
done
expect_error float16-range-command "actuator-array command 1 value: nan is outside a finite number in [-65504, 65504]" \
  "$B" encode actuator-array 0:position:1 1:position:nan
expect_error float16-range-status "actuator-status force: inf is outside a finite number in [-65504, 65504] (float16) or nan (unknown)" \
  "$B" encode actuator-status force=inf
expect_error float16-not-a-number "esc-status current: expected a finite number in [-65504, 65504] (float16), got '1.5V'" \
  "$B" encode esc-status current=1.5V

# Timestamps are parsed exactly (integer nanoseconds): with --timeout-ms 100 two frames of one
# transfer 100 ms apart decode, 100 ms + 1 ns apart time out. More than 9 fraction digits or
# seconds beyond int64 nanoseconds are errors, not mis-scaled or overflowed.
out=$(printf '(1.000000001) 10040A14#43B503000000009F\n(1.050000001) 10040A14#4C0041B05C18FC3F\n(1.100000001) 10040A14#D91C5F\n' | "$B" decode --timeout-ms 50 2>/dev/null)
check stamp-exact-within "esc-status node=20 prio=16 tid=31 error_count=3 voltage=16 current=2.5 temperature=300 rpm=-1000 power=50 index=7" "$out"
out=$(printf '(1.000000001) 10040A14#43B503000000009F\n(1.050000002) 10040A14#4C0041B05C18FC3F\n(1.100000002) 10040A14#D91C5F\n' | "$B" decode --timeout-ms 50 2>/dev/null | grep -c '^error: transfer_timeout id=10040A14')
check stamp-exact-beyond "1" "$out"
out=$(printf '(1700000000.0001000000) 10040A14#D91C5F\n' | "$B" decode 2>/dev/null)
check stamp-ten-digits "error: line 1: bad timestamp '(1700000000.0001000000)': more than 9 fraction digits (finer than 1 ns)" "$out"
out=$(printf '(99999999999999999999.5) 10040A14#D91C5F\n' | "$B" decode 2>/dev/null)
check stamp-huge "error: line 1: bad timestamp '(99999999999999999999.5)': seconds beyond 9223372035 (int64 nanoseconds)" "$out"
out=$(printf '(9223372036.0) 10040A14#D91C5F\n' | "$B" decode 2>/dev/null)
check stamp-just-beyond "error: line 1: bad timestamp '(9223372036.0)': seconds beyond 9223372035 (int64 nanoseconds)" "$out"
out=$(printf '(9223372035.999999999) 10040014#7F\n' | "$B" decode 2>&1 >/dev/null | grep -c 'unparsed=0')
check stamp-largest "1" "$out"
for bad in "(-5.0)" "(1.2.3)" "(1e9)" "(.5)" "(1.)" "(1.000001"; do
  out=$(printf '%s 10040A14#D91C5F\n' "$bad" | "$B" decode 2>/dev/null)
  case "$out" in
    "error: line 1: bad timestamp '$bad': "?*) echo "ok   stamp-bad-$bad";;
    *) echo "FAIL stamp-bad-$bad: $out"; fail=1;;
  esac
done

# Bad arguments: clear message, exit code 2.
"$B" encode esc-raw 9000 >/dev/null 2>&1; check bad-value-exit 2 $?
"$B" encode bogus 1 >/dev/null 2>&1; check bad-type-exit 2 $?
msg=$("$B" encode esc-status volts=3 2>&1 >/dev/null)
case "$msg" in *"unknown field 'volts'"*) echo "ok   bad-field-message";; *) echo "FAIL bad-field-message: $msg"; fail=1;; esac
exit $fail
