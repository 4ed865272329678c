# Cross toolchain: aarch64-linux-gnu (Debian's g++-aarch64-linux-gnu), generic armv8-a.
#
#   cmake -S . -B build-aarch64 -G Ninja --toolchain cmake/toolchains/aarch64-linux-gnu.cmake
#   (or: cmake --preset aarch64; or simply: tools/omav cross)
#
# CPU tuning: OMAV_AARCH64_CPU = "" (generic -march=armv8-a) or a GCC -mcpu name, e.g.
# cortex-a72 (Raspberry Pi 4), cortex-a76 (Raspberry Pi 5), cortex-a78ae (Jetson Orin); the
# files aarch64-rpi4/-rpi5/-jetson-orin.cmake beside this one set it.
#
# Target libraries: Debian arm64 (multiarch) packages unpacked into a private sysroot,
# OMAV_AARCH64_SYSROOT (default: <source>/build-aarch64-sysroot, made by tools/omav-cross).
# Unpacking instead of `apt-get install pkg:arm64` is needed because libyaml-cpp-dev is not
# Multi-Arch: same in Debian 12 (installing :arm64 would remove the native -dev package).
# Packages installed the ordinary multiarch way (/usr/lib/aarch64-linux-gnu) are found too.
#
# Tests run under user-mode emulation: CMAKE_CROSSCOMPILING_EMULATOR = qemu-aarch64 -L
# /usr/aarch64-linux-gnu (no binfmt_misc needed).

set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(OMAV_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${OMAV_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${OMAV_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${OMAV_CROSS_TRIPLE})

# The toolchain file is re-read for every try_compile: pass our knobs through.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES OMAV_AARCH64_CPU OMAV_AARCH64_SYSROOT)

# ---- CPU tuning -------------------------------------------------------------------------
if(NOT DEFINED OMAV_AARCH64_CPU)
  set(OMAV_AARCH64_CPU "" CACHE STRING
      "GCC -mcpu for the target ('' = generic armv8-a; cortex-a72, cortex-a76, cortex-a78ae)")
endif()
if(OMAV_AARCH64_CPU)
  set(_omav_cpu_flags "-mcpu=${OMAV_AARCH64_CPU}")
else()
  set(_omav_cpu_flags "-march=armv8-a")
endif()
set(CMAKE_C_FLAGS_INIT "${_omav_cpu_flags}")
set(CMAKE_CXX_FLAGS_INIT "${_omav_cpu_flags}")

# ---- Target libraries -------------------------------------------------------------------
if(NOT DEFINED OMAV_AARCH64_SYSROOT)
  if(DEFINED ENV{OMAV_AARCH64_SYSROOT})
    set(_omav_sr "$ENV{OMAV_AARCH64_SYSROOT}")
  else()
    get_filename_component(_omav_sr "${CMAKE_CURRENT_LIST_DIR}/../../build-aarch64-sysroot" ABSOLUTE)
  endif()
  set(OMAV_AARCH64_SYSROOT "${_omav_sr}" CACHE PATH
      "Unpacked Debian arm64 packages (tools/omav-cross makes it)")
endif()

# Search order: our unpacked packages, the cross libc/libstdc++, then the host's multiarch
# arm64 directories. Host programs are used as is; libraries/headers/packages must be target.
set(CMAKE_FIND_ROOT_PATH "${OMAV_AARCH64_SYSROOT}" /usr/${OMAV_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# yaml-cpp is linked statically into cross builds (Debian ships libyaml-cpp.a), so the
# onboard binary needs nothing beyond libc/libm/libstdc++/libgcc_s (or just libc/libm with
# OMAV_STATIC_LIBSTDCXX=ON). OMAV_CROSS_SHARED_YAML_CPP=ON keeps Debian's shared config.
if(NOT OMAV_CROSS_SHARED_YAML_CPP AND NOT DEFINED yaml-cpp_DIR)
  set(yaml-cpp_DIR "${CMAKE_CURRENT_LIST_DIR}/yaml-cpp-static")
endif()

# ---- Emulator for tests (and gtest_discover_tests) ---------------------------------------
if(NOT DEFINED CMAKE_CROSSCOMPILING_EMULATOR)
  find_program(OMAV_QEMU_AARCH64 qemu-aarch64)
  if(OMAV_QEMU_AARCH64)
    set(CMAKE_CROSSCOMPILING_EMULATOR "${OMAV_QEMU_AARCH64};-L;/usr/${OMAV_CROSS_TRIPLE}"
        CACHE STRING "Runs target executables on the build host")
  endif()
endif()
