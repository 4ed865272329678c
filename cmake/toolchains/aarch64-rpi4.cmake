# Cross toolchain: aarch64-linux-gnu tuned for Raspberry Pi 4 (BCM2711), -mcpu=cortex-a72.
# Everything else as in aarch64-linux-gnu.cmake.
set(OMAV_AARCH64_CPU cortex-a72 CACHE STRING "GCC -mcpu for the target")
include(${CMAKE_CURRENT_LIST_DIR}/aarch64-linux-gnu.cmake)
