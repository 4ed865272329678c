# Tests mirror the source tree: tests/<area>/**/<name>_test.cpp becomes one GoogleTest
# executable linked against that area's library. Folders needing more (HIL, fuzzers,
# emulated runs) add a tests.cmake file next to their tests; it is included here.
find_package(GTest REQUIRED)
include(GoogleTest)

# Test helpers (tests/support). alloc_counter reads the process's heap hook
# (app/runtime/heap_hook.hpp), the same one omav_fc links: an OBJECT library's objects reach
# only the targets that link it directly, so every test executable links omav_heap_hook itself.
add_library(omav_test_support OBJECT support/alloc_counter.cpp)
target_include_directories(omav_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_test_support PUBLIC GTest::gtest omav_heap_hook)
omav_strict_warnings(omav_test_support)

# Warnings of test code: the strict set (cmake/OmavTargets.cmake) as -Werror. gtest's and
# gmock's macros are not a problem for it (GTest's headers are system headers).
function(omav_test_warnings target)
  omav_strict_warnings(${target})
endfunction()

set(OMAV_TEST_LIBS_core omav_core)
set(OMAV_TEST_LIBS_hal omav_hal)
set(OMAV_TEST_LIBS_drivers omav_drivers)
set(OMAV_TEST_LIBS_sim_hal omav_sim_hal)
set(OMAV_TEST_LIBS_app omav_app_libs)

# Test executables whose cases must not run at the same time (ctest RESOURCE_LOCK). The
# omav_fc end-to-end cases fly real-time SCHED_FIFO threads pinned to CPU0/CPU1: two at once
# disturb each other's timing, and the cpu-freeze fault holds CPU0 for 100 ms.
set(OMAV_TEST_RESOURCE_LOCK_app_runtime_omav_fc_omav_fc_test rt_cpus)
set(OMAV_TEST_RESOURCE_LOCK_app_runtime_omav_fc_omav_fc_operator_test rt_cpus)
set(OMAV_TEST_RESOURCE_LOCK_app_runtime_omav_fc_omav_fc_dds_test rt_cpus)

# omav_add_gtest(<source> <libs...>): one executable per test file.
function(omav_add_gtest src)
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  string(REGEX REPLACE "\\.cpp$" "" _name ${_rel})
  string(REPLACE "/" "_" _name ${_name})
  add_executable(${_name} ${src})
  target_link_libraries(${_name} PRIVATE ${ARGN} omav_test_support omav_heap_hook GTest::gtest_main Threads::Threads)
  omav_test_warnings(${_name})
  target_compile_definitions(${_name} PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              OMAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(DEFINED OMAV_TEST_RESOURCE_LOCK_${_name})
    # RUN_SERIAL too: these cases measure real-time tracking against omav_sim, so no other
    # test (the 20 s fuzzer, the lock-step simulations) may load the CPUs meanwhile.
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit"
                         RESOURCE_LOCK ${OMAV_TEST_RESOURCE_LOCK_${_name}} RUN_SERIAL TRUE)
  elseif(_name MATCHES "^drivers_dds_")
    # DDS stays on loopback even in a test that forgot use_loopback_config() (which sets the
    # same value in the process): CYCLONEDDS_URI from ctest too.
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit"
                         ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml")
  else()
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
  endif()
endfunction()

# tests/core/<sub>/ link only omav_core_<sub> (a folder's tests build without the others),
# plus what OMAV_TEST_EXTRA_core_<sub> names (the EKF tests' hover harness lives in sim_hal/).
set(OMAV_TEST_EXTRA_core_estimation omav_sim_hal_hover)
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
foreach(_t ${_tests})
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR}/core ${_t})
  string(REGEX REPLACE "/.*" "" _sub ${_rel})
  if(_sub STREQUAL "math")
    set(_sub model)
  endif()
  if(TARGET omav_core_${_sub})
    omav_add_gtest(${_t} omav_core_${_sub} ${OMAV_TEST_EXTRA_core_${_sub}})
  else()
    omav_add_gtest(${_t} omav_core)
  endif()
endforeach()
foreach(_area hal drivers sim_hal)
  file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_area}/*_test.cpp)
  foreach(_t ${_tests})
    if(_t MATCHES "/drivers/dds/")
      # drivers/dds is its own library (omav_dds, Cyclone DDS); absent with OMAV_DDS=OFF.
      if(TARGET omav_dds)
        omav_add_gtest(${_t} omav_dds)
      endif()
    else()
      omav_add_gtest(${_t} ${OMAV_TEST_LIBS_${_area}})
    endif()
  endforeach()
endforeach()
# tests/app/<sub>/ link the library of app/<sub> where one is named here, else everything.
set(OMAV_TEST_LIBS_app_config omav_config)
set(OMAV_TEST_LIBS_app_flight omav_flight omav_sim_hal)
set(OMAV_TEST_LIBS_app_compose omav_compose)
set(OMAV_TEST_LIBS_app_telemetry omav_telemetry)
set(OMAV_TEST_LIBS_app_omav_sim omav_simrun)
set(OMAV_TEST_LIBS_app_trajectory omav_trajectory)
set(OMAV_TEST_LIBS_app_ops omav_ops omav_config)
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*_test.cpp)
foreach(_t ${_tests})
  if(_t MATCHES "_dds_test\\.cpp$" AND NOT TARGET omav_dds)
    continue()  # omav_fc over DDS: needs drivers/dds (absent with OMAV_DDS=OFF)
  endif()
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR}/app ${_t})
  string(REGEX REPLACE "/.*" "" _sub ${_rel})
  if(DEFINED OMAV_TEST_LIBS_app_${_sub})
    omav_add_gtest(${_t} ${OMAV_TEST_LIBS_app_${_sub}})
  else()
    omav_add_gtest(${_t} omav_app_libs)
  endif()
endforeach()

file(GLOB_RECURSE _extra CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(_e ${_extra})
  include(${_e})
endforeach()

if(OMAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(_b ${_benches})
    get_filename_component(_n ${_b} NAME_WE)
    add_executable(${_n} ${_b})
    target_link_libraries(${_n} PRIVATE omav_app_libs omav_sim_hal_hover benchmark::benchmark)
    omav_test_warnings(${_n})
  endforeach()
endif()
