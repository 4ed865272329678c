# Cross toolchain: aarch64-linux-gnu tuned for Raspberry Pi 5 (BCM2712), -mcpu=cortex-a76.
# Everything else as in aarch64-linux-gnu.cmake.
set(OMAV_AARCH64_CPU cortex-a76 CACHE STRING "GCC -mcpu for the target")
include(${CMAKE_CURRENT_LIST_DIR}/aarch64-linux-gnu.cmake)
