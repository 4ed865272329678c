cmake_minimum_required(VERSION 3.22)
project(omav VERSION 0.1.0 LANGUAGES CXX)

# omav: real-time NMPC flight controller for overactuated tilt-rotor MAVs.
# Target graph (one direction): omav_core <- omav_hal <- {omav_drivers, omav_sim_hal} <- app
# (in app: omav_flight links only core + hal; omav_compose joins it to omav_config). The
# include direction is checked by tools/check-layering (ctest layering_includes).

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OMAV_BUILD_TESTS "Build unit tests" ON)
option(OMAV_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
set(OMAV_SANITIZE "" CACHE STRING "Sanitizers to enable: '' (none), 'address,undefined' or 'thread'")
set_property(CACHE OMAV_SANITIZE PROPERTY STRINGS "" "address,undefined" "address" "undefined" "thread")
option(OMAV_STATIC_LIBSTDCXX "Link libstdc++/libgcc statically (onboard deployment)" OFF)
# Tuned build (issue 14): -march=native, i.e. the SIMD level of the build machine (AVX2/FMA or
# AVX-512 on x86, the host's NEON/SVE on aarch64) for every target. The default build keeps
# the generic baseline (x86-64: SSE2; aarch64: armv8-a NEON). Binaries of this build run only on
# CPUs with the build machine's instruction set.
option(OMAV_NATIVE "Build with -march=native (tuned for the build machine)" OFF)
# A named SIMD level instead (issue 14 item 1), portable to every CPU of that level, e.g.
# x86-64-v3 (AVX2 + FMA: Haswell, Zen and later), x86-64-v4 (AVX-512), armv8.2-a: passed as
# -march=OMAV_MARCH to every target. Empty (the default): the generic baseline above. The
# QP kernels (core/qp/fixed_kernels.hpp) take their packet width from it. Measured on the dev
# VM (docs/nmpc-measurements.md): x86-64-v3 gives the fastest Riccati factorisation there, faster
# than -march=native, whose -mtune=znver3 schedules the FMA accumulations worse.
# omav_fc and omav_sim of a tuned build check at load time that the CPU has every extension the
# compiler was allowed to use and otherwise exit 70 naming the missing ones, before any tuned
# code runs (app/runtime/build_isa.hpp), instead of a SIGILL in whatever branch first uses one.
set(OMAV_MARCH "" CACHE STRING "Build with -march=OMAV_MARCH (e.g. x86-64-v3); empty: baseline")
# ROS 2 on the wire (issue 13): drivers/dds with Eclipse Cyclone DDS 0.10 (Debian 12:
# cyclonedds-dev, cyclonedds-tools; tools/omav installs them). The aarch64 cross presets turn
# it off (no arm64 Cyclone in their sysroot).
option(OMAV_DDS "Build the ROS 2 / Cyclone DDS layer (drivers/dds)" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(OmavTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(OMAV_SANITIZE)
  add_compile_options(-fsanitize=${OMAV_SANITIZE} -fno-omit-frame-pointer)  # debug level: the build type (tools/omav-sanitize: -g1)
  add_link_options(-fsanitize=${OMAV_SANITIZE})
endif()
if(OMAV_NATIVE)
  add_compile_options(-march=native)
elseif(OMAV_MARCH)
  add_compile_options(-march=${OMAV_MARCH})
endif()
if(OMAV_STATIC_LIBSTDCXX)
  add_link_options(-static-libstdc++ -static-libgcc)
endif()

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(sim_hal)
add_subdirectory(app)

if(OMAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
