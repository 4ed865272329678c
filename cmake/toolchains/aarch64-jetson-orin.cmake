# Cross toolchain: aarch64-linux-gnu tuned for NVIDIA Jetson AGX/NX Orin, -mcpu=cortex-a78ae.
# Everything else as in aarch64-linux-gnu.cmake.
set(OMAV_AARCH64_CPU cortex-a78ae CACHE STRING "GCC -mcpu for the target")
include(${CMAKE_CURRENT_LIST_DIR}/aarch64-linux-gnu.cmake)
