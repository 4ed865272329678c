# CAN HAL hardware-in-the-loop (issue 6 (a)): frames sent at 200 Hz by the CAN HAL over a real
# kernel CAN stack (host vcan, or a User-Mode Linux guest via tools/vcan-run), captured by
# can-utils candump, decode to the commanded rotor speeds and tilt angles, without loss.
add_executable(can_hil ${CMAKE_CURRENT_LIST_DIR}/can_hil.cpp)
target_link_libraries(can_hil PRIVATE omav_drivers omav_config omav_can_text)
omav_test_warnings(can_hil)
set(OMAV_HIL_SECONDS 5 CACHE STRING "Seconds of 200 Hz traffic in the CAN HIL test")
add_test(NAME drivers_can_hil_a
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run
                 sh ${CMAKE_CURRENT_LIST_DIR}/hil_a.sh $<TARGET_FILE:can_hil>
                 ${PROJECT_SOURCE_DIR}/config/omav.yaml ${OMAV_HIL_SECONDS} vcan0)
set_tests_properties(drivers_can_hil_a PROPERTIES LABELS "hil" TIMEOUT 240
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=200")

# tools/vcan-run itself: vcan0 exists inside, output and exit code come back to the host.
add_test(NAME drivers_vcan_run_passthrough
         COMMAND sh -c "out=$(${PROJECT_SOURCE_DIR}/tools/vcan-run sh -c 'ip link show vcan0 >/dev/null && cat /proc/sys/kernel/sched_rt_runtime_us; echo to-stderr >&2; exit 3' 2>/dev/null); rc=$?; echo \"out=$out rc=$rc\"; [ \"$out\" = \"-1\" ] || [ \"$out\" = \"$(cat /proc/sys/kernel/sched_rt_runtime_us)\" ] || exit 1; [ $rc = 3 ]")
set_tests_properties(drivers_vcan_run_passthrough PROPERTIES LABELS "hil" TIMEOUT 120
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=100")

# Not in ctest: hil_telemetry.sh (CAN HAL health against can_plant_emulator, silent-ESC
# fault, without omav_fc; the closed-loop esc-silent test below covers the same fault through
# omav_fc). Before the batched I/O, under UML 1200 HAL ticks took 10.7-14.5 s instead of 6 s
# and the check failed (healthy in 0-66 % of ticks). Re-measured 09:12 (load 2.6) with batched
# I/O: 1200 ticks in 6.00 s, the emulator decoded 1200/1200, healthy 1001/1001 ticks in the
# healthy run, but the silent run had 43 unhealthy ticks of 400 before the fault: still FAIL. The shared-socket receive path itself is verified by
# drivers_socketcan_hil (CanHalReceivesTelemetryWhileSending). Run by hand where vcan exists:
#   tools/vcan-run sh tests/drivers/can_hal/hil_telemetry.sh BUILD/tests/can_hil \
#       BUILD/app/can_plant_emulator/can_plant_emulator config/omav.yaml 6 vcan0

# HIL (c), bus flood: the same 200 Hz traffic while cangen floods the bus with random frames.
add_test(NAME drivers_can_hil_a_flood
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run
                 sh ${CMAKE_CURRENT_LIST_DIR}/hil_a.sh $<TARGET_FILE:can_hil>
                 ${PROJECT_SOURCE_DIR}/config/omav.yaml ${OMAV_HIL_SECONDS} vcan0)
set_tests_properties(drivers_can_hil_a_flood PROPERTIES LABELS "hil" TIMEOUT 240
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=200;FLOOD=1")

# omav_fc's --hal can glue (app/omav_fc/can_bridge.cpp is part of the omav_fc executable, so
# it is compiled into this test too): state time base, heap-free state path, clock, errors.
omav_add_gtest(${CMAKE_CURRENT_LIST_DIR}/fc_can_bridge_check.cpp omav_drivers omav_runtime omav_config omav_flight
               omav_telemetry omav_sim_hal)
target_sources(drivers_can_hal_fc_can_bridge_check PRIVATE ${PROJECT_SOURCE_DIR}/app/omav_fc/can_bridge.cpp)

# `omav_fc --hal can` without the interface: a clear error and a non-zero exit (runs anywhere,
# no vcan needed).
add_test(NAME drivers_can_fc_missing_iface
         COMMAND sh -c "out=$($<TARGET_FILE:omav_fc> --hal can --iface omavnocan0 --no-rt --duration 1 --out ${CMAKE_CURRENT_BINARY_DIR}/can_fc_missing 2>&1); rc=$?; echo \"$out rc=$rc\"; [ $rc = 1 ] && echo \"$out\" | grep -q \"CAN interface 'omavnocan0' does not exist\"")

# HIL (b)/(c) closed loop: tests/drivers/can_hal/hil_closed_loop.sh flies `omav_fc --hal can`
# against can_plant_emulator on vcan0 (through tools/vcan-run; User-Mode Linux here) and checks
# the files the flight wrote (hil_closed_loop_check.py). Registered by default (labels hil and
# hil-closed-loop, RUN_SERIAL: the guest wants the host to itself), ~80-105 s together:
#   fly        15 s figure eight: position RMSE within 20 % of omav_sim's, >190 Hz, no failsafe
#   esc-silent ESC 3 silent 0.2 s after take-off (10 Hz telemetry) -> failsafe actuator_error
#              within 1 s, the silent ESC and the write errors counted
#   link-flap  vcan0 down 0.25 s at 4 s (can_hil flap): link-down counted, write errors ->
#              actuator failsafe (PD flies on), socket reopened, commands reach the emulator
#              again, no disarm, position error < 0.5 m, rate kept
#   flood      from 1 s to 7 s, cangen 500/s random 29-bit frames + 100/s random frames under
#              esc.Status's id: rate and tracking kept (RMSE within 50 %, no failsafe), each
#              targeted frame counted as faulty by the reassembler (or as a kernel drop)
#   malformed  10 rounds (0.4 s apart) of hand-made esc.Status transfers: bad CRC, toggle
#              error, missing end, truncated payload — each counted exactly once per round,
#              tracking kept, no failsafe
# What made them reliable here (2026-12-12). Before (08:32, load 1.7): alloc loop 184 Hz (88
# overruns, wake p99 17.6 ms), alloc compute p50 553 us, RMSE ratio 1.9; under load 2.3-5:
# 45-104 Hz. Changes: batched CAN/UDP I/O (sendmmsg/recvmmsg, clock read once per batch or
# not at all: strace inside the guest counts per 200 Hz tick ~15 -> ~5.5 syscalls in omav_fc's
# allocation thread and ~21 -> ~4 per wake-up in the emulator); the emulator applies commands
# at their kernel receive time, stamps states with the plant's time and wakes 1 ms before
# omav_fc's allocation tick (this took the fly ratio from 1.11-1.30 to 1.03-1.04); the HIL
# config copy allows 15 stale-state periods (the guest's 30-40 ms host-side stalls); the
# guest runs SCHED_RR 1 on the host (tools/vcan-run); link flap and floods timed exactly.
# Measured after, 15 s fly / 10 s faults:
#   08:56-08:59, load 0.5-0.85: 199-200 Hz, compute p50 224-244 us p99 385-660 us, wake p50
#     100-121 us p99 0.3-2.6 ms; fly ratio 1.034/1.040/1.037, flood 1.08, malformed 1.04
#   09:24-09:27 `ctest -L hil -j2`, load 3.1-4.8 (other work on the host): 10/10 passed
#   09:27-09:29 with two busy host loops + other work, load 4.3-4.6: 5/5 passed; fly 198.9 Hz,
#     compute p50 384 us p99 677 us, wake p99 1.1 ms, ratio 1.034; link-flap 192.6 Hz; flood
#     1.074; malformed 1.014; esc-silent failsafe 0.51 s after take-off
#   Without SCHED_RR on the host, two busy loops made 3-5 of 6 runs fail (184-187 Hz,
#   ratio 2-2.7). Telemetry 20 Hz (TELEM_HZ=20) flew too (ratio 1.02-1.13 at load 2.5-4.6).
# -DOMAV_HIL_CLOSED_LOOP_TESTS=OFF leaves them out.
option(OMAV_HIL_CLOSED_LOOP_TESTS "Register the closed-loop CAN HIL tests (label hil, hil-closed-loop)" ON)
if(OMAV_HIL_CLOSED_LOOP_TESTS)
  foreach(mode fly esc-silent link-flap flood malformed)
    set(_env "OMAV_VCAN_TIMEOUT=200")
    if(mode STREQUAL "fly")
      set(_secs 15)
    elseif(mode STREQUAL "esc-silent")
      # the fault 0.2 s after take-off, 10 Hz telemetry (0.35 s timeouts)
      set(_secs 6)
      list(APPEND _env "FAULT_AT=0.2" "TELEM_HZ=10")
    elseif(mode STREQUAL "link-flap")
      set(_secs 10)
      list(APPEND _env "FAULT_AT=4" "DOWN_S=0.25" "CAN_HIL=$<TARGET_FILE:can_hil>")
    else()
      set(_secs 10)
      list(APPEND _env "FAULT_AT=1" "OMAV_CAN=$<TARGET_FILE:omav_can>")
    endif()
    add_test(NAME drivers_can_hil_closed_loop_${mode}
             COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/hil_closed_loop.sh ${mode} $<TARGET_FILE:omav_fc>
                     $<TARGET_FILE:can_plant_emulator> $<TARGET_FILE:omav_sim>
                     ${PROJECT_SOURCE_DIR}/config/omav.yaml ${_secs} ${CMAKE_CURRENT_BINARY_DIR}/hil_closed_loop_${mode})
    set_tests_properties(drivers_can_hil_closed_loop_${mode} PROPERTIES LABELS "hil;hil-closed-loop" TIMEOUT 240
                         RUN_SERIAL TRUE ENVIRONMENT "${_env}")
  endforeach()
else()
  message(STATUS "CAN closed-loop HIL tests not registered (-DOMAV_HIL_CLOSED_LOOP_TESTS=OFF)")
endif()
