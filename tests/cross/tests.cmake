# Cross-build checks (issue 7). Except for the systemd-unit check (label deploy), active only
# when cross compiling (toolchain cmake/toolchains/aarch64-*.cmake).
#
#   ctest -L cross          ELF/arch/NEEDED checks of every cross output, then the core
#                           (incl. allocation) and driver-codec unit tests under
#                           CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64 -L /usr/aarch64-linux-gnu).
#
# Each selected test executable is one ctest test (not one per test case: a qemu start costs
# ~0.2 s, and the set must stay lean). GoogleTest death tests are filtered out
# (--gtest_filter=-*DeathTest*): fork() hangs under qemu-aarch64. Results go to
# <build>/cross-results/<exe>.json so tools/omav-cross --compare can diff them against a
# native run of the same executables.

# The shipped systemd unit (tools/deploy/omav-fc.service) uses only flags omav_fc accepts.
# Native and cross (there through the emulator: the check is of the target binary).
if(TARGET omav_fc)
  add_test(NAME deploy.unit_flags.omav_fc
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_unit_flags.sh
                   ${PROJECT_SOURCE_DIR}/tools/deploy/omav-fc.service
                   ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:omav_fc>)
  if(CMAKE_CROSSCOMPILING)
    set(_unit_labels "deploy;cross;cross-emulated")
  else()
    set(_unit_labels "deploy")
  endif()
  set_tests_properties(deploy.unit_flags.omav_fc PROPERTIES LABELS "${_unit_labels}" TIMEOUT 60)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

# Test executables (target names) run under emulation: all of core (math, model, allocation,
# control, estimation, nmpc, qp, reference) and the drivers' pure codecs (DroneCAN frames, the
# CAN actuator mapping, the UDP state packet). A plain variable so edits reach existing
# build dirs; -DOMAV_CROSS_TEST_REGEX_OVERRIDE=... replaces it.
set(OMAV_CROSS_TEST_REGEX "^(core_.*|drivers_(dronecan|can_hal|udp_state)_.*)_test$")
if(OMAV_CROSS_TEST_REGEX_OVERRIDE)
  set(OMAV_CROSS_TEST_REGEX "${OMAV_CROSS_TEST_REGEX_OVERRIDE}")
endif()
set(OMAV_CROSS_DEPLOY_TARGETS omav_fc omav_can CACHE STRING
    "Onboard executables built and ELF-checked by the cross build (those that exist)")
set(OMAV_CROSS_GTEST_FILTER "-*DeathTest*" CACHE STRING
    "gtest filter for emulated runs (death tests fork, which hangs under qemu-aarch64)")
# Long closed-loop / Monte-Carlo cases (native: seconds; qemu: 0.5-2 min each) stay out of the
# default emulated run so it takes about a minute: they prove algorithms, which the native
# suite does; under emulation the point is aarch64 code generation and arithmetic, which
# every other case of the same code exercises. OMAV_CROSS_FULL=ON (tools/omav cross --full)
# runs them too.
# (A plain variable, not a cache entry, so that editing the list reaches existing build dirs.)
set(OMAV_CROSS_SLOW_CASES
    "NmpcController.ClosedLoopFigureEight*:NmpcController.LeadAndLateralForceBound*:EkfConsistency.*:RiccatiIpm.NmpcSizedRandomInstances*:NmpcController.WarmStartNeverNeedsMoreQpIterations*:NmpcController.ForcedEarlyTermination*:MinPowerAllocation.ThrustCap*:MinPowerAllocation.ThrustFloor*:MinPowerAllocation.ConvergesToTheIndependentMinimum*")
option(OMAV_CROSS_FULL "Emulated run includes OMAV_CROSS_SLOW_CASES" OFF)
set(_filter "${OMAV_CROSS_GTEST_FILTER}")
if(NOT OMAV_CROSS_FULL AND OMAV_CROSS_SLOW_CASES)
  set(_filter "${_filter}:${OMAV_CROSS_SLOW_CASES}")
endif()
file(WRITE ${CMAKE_BINARY_DIR}/cross-filter.txt "${_filter}\n")
option(OMAV_CROSS_PER_CASE_TESTS
       "Keep gtest_discover_tests' per-case tests in the cross build (they include death tests)" OFF)

# The per-case tests that omav_add_gtest() discovered would run every case in its own qemu
# process and include death tests that hang; in a cross build only the per-executable tests
# below are registered.
# Deferred to the end of tests/CMakeLists.txt, so that gtest executables added by other
# folders' tests.cmake (included after this file) are covered too.
if(NOT OMAV_CROSS_PER_CASE_TESTS)
  cmake_language(DEFER DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                 CALL set_property DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTY TEST_INCLUDE_FILES "")
endif()

set(_cross_dir ${CMAKE_CURRENT_LIST_DIR})
set(_results ${CMAKE_BINARY_DIR}/cross-results)
file(MAKE_DIRECTORY ${_results})

# Test targets, named like omav_add_gtest() names them (tests/core/math/x_test.cpp ->
# core_math_x_test).
set(_cross_tests "")
file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(_src ${_srcs})
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${_src})
  string(REGEX REPLACE "\\.cpp$" "" _name ${_rel})
  string(REPLACE "/" "_" _name ${_name})
  if(TARGET ${_name} AND _name MATCHES "${OMAV_CROSS_TEST_REGEX}")
    list(APPEND _cross_tests ${_name})
  endif()
endforeach()

set(_cross_deploy "")
foreach(_t ${OMAV_CROSS_DEPLOY_TARGETS})
  if(TARGET ${_t})
    list(APPEND _cross_deploy ${_t})
  endif()
endforeach()

# One target builds everything the cross check needs.
add_custom_target(omav_cross)
if(_cross_tests OR _cross_deploy)
  add_dependencies(omav_cross ${_cross_tests} ${_cross_deploy})
endif()

# Allowed DT_NEEDED entries: the C runtime, plus libstdc++/libgcc_s unless linked statically.
set(_needed_args "")
if(OMAV_STATIC_LIBSTDCXX)
  list(APPEND _needed_args --static-libstdcxx)
endif()
set(OMAV_CROSS_MAX_GLIBC "" CACHE STRING
    "Newest glibc the target distribution has (e.g. 2.35 for Ubuntu 22.04); '' = no check")
if(OMAV_CROSS_MAX_GLIBC)
  list(APPEND _needed_args --max-glibc ${OMAV_CROSS_MAX_GLIBC})
endif()
if(OMAV_CROSS_SHARED_YAML_CPP)
  list(APPEND _needed_args --allow "libyaml-cpp\\.so\\..*")
endif()

foreach(_t ${_cross_deploy} ${_cross_tests})
  add_test(NAME cross.elf.${_t}
           COMMAND bash ${_cross_dir}/check_elf.sh ${_needed_args} $<TARGET_FILE:${_t}>)
  set_tests_properties(cross.elf.${_t} PROPERTIES LABELS "cross;cross-elf")
endforeach()

foreach(_t ${_cross_tests})
  # A target name as COMMAND gets CMAKE_CROSSCOMPILING_EMULATOR prepended by CMake.
  add_test(NAME cross.run.${_t}
           COMMAND ${_t} --gtest_filter=${_filter}
                   --gtest_output=json:${_results}/${_t}.json)
  set_tests_properties(cross.run.${_t} PROPERTIES LABELS "cross;cross-emulated" TIMEOUT 240)
endforeach()

# The onboard binaries must at least start and parse their command line under emulation.
foreach(_t ${_cross_deploy})
  add_test(NAME cross.help.${_t} COMMAND ${_t} --help)
  set_tests_properties(cross.help.${_t} PROPERTIES LABELS "cross;cross-emulated" TIMEOUT 60)
endforeach()

# End-to-end on the target binaries, under emulation: omav_can frames a 12-ESC RawCommand and
# decodes it back (values chosen to hit both int14 limits and the sign bit); omav_fc proves its
# heap/lock monitor hooks work on aarch64 (the numbers the flight status line reports).
string(REPLACE ";" " " _emu "${CMAKE_CROSSCOMPILING_EMULATOR}")
if(TARGET omav_can)
  set(_vals 0 100 -200 8191 -8192 5 6 7 8 9 10 11)
  string(REPLACE ";" " " _vals_s "${_vals}")
  string(REPLACE ";" "," _vals_c "${_vals}")
  add_test(NAME cross.roundtrip.omav_can
           COMMAND bash -c "set -o pipefail; ${_emu} $<TARGET_FILE:omav_can> encode esc-raw --node 100 --tid 3 ${_vals_s} | ${_emu} $<TARGET_FILE:omav_can> decode")
  set_tests_properties(cross.roundtrip.omav_can PROPERTIES LABELS "cross;cross-emulated" TIMEOUT 60
    PASS_REGULAR_EXPRESSION "esc-raw node=100 prio=[0-9]+ tid=3 n=12 cmd=${_vals_c}[^0-9,]")
endif()
if(TARGET omav_fc)
  add_test(NAME cross.selftest.omav_fc COMMAND omav_fc --self-test-monitors)
  set_tests_properties(cross.selftest.omav_fc PROPERTIES LABELS "cross;cross-emulated" TIMEOUT 60
    PASS_REGULAR_EXPRESSION "\"allocations\":[1-9][0-9]*,\"c_allocations\":[1-9][0-9]*,\"hooks_installed\":true,\"locks\":[1-9]")
endif()

# For tools/omav-cross (--compare and the summary).
string(REPLACE ";" "\n" _lst "${_cross_tests}")
file(WRITE ${CMAKE_BINARY_DIR}/cross-tests.txt "${_lst}\n")
string(REPLACE ";" "\n" _lst "${_cross_deploy}")
file(WRITE ${CMAKE_BINARY_DIR}/cross-deploy.txt "${_lst}\n")
message(STATUS "omav cross: CPU '${OMAV_AARCH64_CPU}', emulator '${CMAKE_CROSSCOMPILING_EMULATOR}'")
message(STATUS "omav cross: onboard targets: ${_cross_deploy}")
message(STATUS "omav cross: emulated tests: ${_cross_tests}")
message(STATUS "omav cross: gtest filter: ${_filter}")
