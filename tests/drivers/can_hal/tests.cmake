# CAN HAL hardware-in-the-loop (issue 6 (a)): frames sent at 200 Hz by the CAN HAL over a real
# kernel CAN stack (host vcan, or a User-Mode Linux guest via tools/vcan-run), captured by
# can-utils candump, decode to the commanded rotor speeds and tilt angles, without loss.
add_executable(can_hil ${CMAKE_CURRENT_LIST_DIR}/can_hil.cpp)
target_link_libraries(can_hil PRIVATE omav_drivers omav_config omav_can_text)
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

# Not in ctest yet: hil_telemetry.sh (CAN HAL health against can_plant_emulator, silent-ESC
# fault). Under User-Mode Linux on this loaded 2-core host the single guest CPU cannot carry
# 200 Hz x 8 command frames plus the emulator and its telemetry: with the emulator running,
# 1200 HAL ticks took 10.7-14.5 s of wall time instead of 6 s, the emulator saw 10-60 % of the
# commands, the HAL saw telemetry gaps longer than the health timeouts, and the check failed
# (healthy in 0-66 % of ticks, telemetry at 25 or 10 Hz, ksoftirqd at FIFO 90). The shared-socket receive path itself is verified by
# drivers_socketcan_hil (CanHalReceivesTelemetryWhileSending). Run by hand where vcan exists:
#   tools/vcan-run sh tests/drivers/can_hal/hil_telemetry.sh BUILD/tests/can_hil \
#       BUILD/sim_hal/programs/can_plant_emulator/can_plant_emulator config/omav.yaml 6 vcan0

# HIL (c), bus flood: the same 200 Hz traffic while cangen floods the bus with random frames.
add_test(NAME drivers_can_hil_a_flood
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run
                 sh ${CMAKE_CURRENT_LIST_DIR}/hil_a.sh $<TARGET_FILE:can_hil>
                 ${PROJECT_SOURCE_DIR}/config/omav.yaml ${OMAV_HIL_SECONDS} vcan0)
set_tests_properties(drivers_can_hil_a_flood PROPERTIES LABELS "hil" TIMEOUT 240
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=200;FLOOD=1")

# omav_fc's --hal can glue (app/omav_fc/can_bridge.cpp is part of the omav_fc executable, so
# it is compiled into this test too): state time base, heap-free state path, clock, errors.
omav_add_gtest(${CMAKE_CURRENT_LIST_DIR}/fc_can_bridge_check.cpp omav_drivers omav_runtime)
target_sources(drivers_can_hal_fc_can_bridge_check PRIVATE ${PROJECT_SOURCE_DIR}/app/omav_fc/can_bridge.cpp)

# `omav_fc --hal can` without the interface: a clear error and a non-zero exit (runs anywhere,
# no vcan needed).
add_test(NAME drivers_can_fc_missing_iface
         COMMAND sh -c "out=$($<TARGET_FILE:omav_fc> --hal can --iface omavnocan0 --no-rt --duration 1 --out ${CMAKE_CURRENT_BINARY_DIR}/can_fc_missing 2>&1); rc=$?; echo \"$out rc=$rc\"; [ $rc = 1 ] && echo \"$out\" | grep -q \"CAN interface 'omavnocan0' does not exist\"")

# HIL (b)/(c) closed loop: tests/drivers/can_hal/hil_closed_loop.sh flies `omav_fc --hal can`
# against can_plant_emulator on vcan0 (through tools/vcan-run): fly (figure eight 15 s, position
# RMSE within 20 % of omav_sim's, ~200 Hz kept, no failsafe), esc-silent (ESC 3 stops
# reporting mid-flight → failsafe reason actuator_error), link-flap (vcan0 down 0.3 s mid-
# flight → rate kept, errors and the link-down event counted, socket reopened, still flying).
# NOT registered by default: inside User-Mode Linux on the project's loaded 2-core host
# (load average 2.3-5 from the other builds) the single guest CPU cannot carry omav_fc's 200 Hz
# loop with 8 CAN frames per tick plus the emulator. Measured 2026-12-12, 15 s figure eight,
# TELEM_HZ=5 (esc/actuator Status per device; health timeouts 0.7 s):
#   emulator FIFO 85 (above the sender, default): alloc loop 72-95 Hz achieved (1146-1463
#     cycles in 15 s; wake latency p99 33-65 ms; alloc compute p50 1.0-6.9 ms incl. the 8
#     writes), NMPC failsafe (nmpc_unhealthy) after 0.7-1.2 s, PD flies the rest: position
#     RMSE 0.118-0.121 m vs omav_sim's 0.0042 m (ratio ~28), one run lost the vehicle
#     (3.8 m); the bus lost nothing (emulator decoded 856/858 .. 1146/1146 RawCommands and
#     ArrayCommands, 0 kernel drops, 0 CRC/toggle errors);
#   same with sensor noise off (the script's fly default since; omav_sim 0.0034 m) at load
#     4.2: alloc 45 Hz (wake p99 95 ms), NMPC failsafe at 0.65 s, vehicle lost (8.2 m RMSE),
#     failsafe disarm at 6.8 s;
#   emulator FIFO 80 (equal): 85 Hz, same failsafe, RMSE 0.1185 m;
#   emulator FIFO 70 (below): alloc ~190 Hz (wake p99 4.7 ms) but the emulator starves
#     (279 state samples in 15 s instead of 3000): arming refused, no flight.
# esc-silent (ESC 3 silent 0.2 s after take-off, 10 Hz telemetry, 6 s): passed 2 of 4 runs
# (failsafe reason actuator_error 0.699/0.705 s after take-off, escs_silent=1, 209-215 write
# errors, disarm after 200 consecutive errors at 65-67 Hz); in the other two the NMPC failsafe
# (UML stalls) came first. link-flap passed every check but the rate (link-down/reopen counted, 345 frames dropped
# while down, 189 write errors, PD kept flying, max position error 0.26 m; a repeat at load 4.7: telemetry gaps faulted the
# health, actuator_error failsafe at 3.75 s and disarm at 5.85 s, before the flap); esc-silent could
# not isolate a fault injected at 7.5 s (telemetry gaps from the stalls had faulted the health
# before it at 5 Hz telemetry). On a machine with host vcan, or an idle host, configure with
# -DOMAV_HIL_CLOSED_LOOP=ON and run `ctest -L hil-closed-loop`.
option(OMAV_HIL_CLOSED_LOOP "Register the closed-loop CAN HIL tests (label hil-closed-loop)" OFF)
if(OMAV_HIL_CLOSED_LOOP)
  # esc-silent: the ESC goes silent 0.2 s after take-off with 10 Hz telemetry (0.35 s
  # timeouts), so the fault is detected before UML stalls can trip the NMPC failsafe.
  foreach(mode fly esc-silent link-flap)
    set(_secs 15)
    set(_env "OMAV_VCAN_TIMEOUT=240")
    if(mode STREQUAL "esc-silent")
      set(_secs 6)
      set(_env "OMAV_VCAN_TIMEOUT=240;FAULT_AT=0.2;TELEM_HZ=10")
    endif()
    add_test(NAME drivers_can_hil_closed_loop_${mode}
             COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/hil_closed_loop.sh ${mode} $<TARGET_FILE:omav_fc>
                     $<TARGET_FILE:can_plant_emulator> $<TARGET_FILE:omav_sim>
                     ${PROJECT_SOURCE_DIR}/config/omav.yaml ${_secs} ${CMAKE_CURRENT_BINARY_DIR}/hil_closed_loop_${mode})
    set_tests_properties(drivers_can_hil_closed_loop_${mode} PROPERTIES LABELS "hil-closed-loop" TIMEOUT 300
                         RUN_SERIAL TRUE ENVIRONMENT "${_env}")
  endforeach()
else()
  message(STATUS "CAN closed-loop HIL tests (hil-closed-loop) not registered: -DOMAV_HIL_CLOSED_LOOP=ON "
                 "(see tests/drivers/can_hal/tests.cmake for why)")
endif()
