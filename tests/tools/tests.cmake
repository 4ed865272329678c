# tools/plot (a script for people): its geodesic attitude error against an independent
# quaternion computation and an end-to-end run on a synthetic log folder. Default run.
# Run with the interpreter of tools/plot's shebang (Debian's, with python3-matplotlib from
# tools/omav's package list), not whichever python3 CMake finds first.
add_test(NAME tools_plot COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/plot_test.py)
set_tests_properties(tools_plot PROPERTIES LABELS "unit" TIMEOUT 120)

# tools/qemu-icount (the aarch64 instruction counts of docs/nmpc-measurements.md) against a
# loop of known length, run under qemu-x86_64 (qemu-user: tools/omav test installs it).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING AND NOT OMAV_SANITIZE)
  add_executable(omav_qemu_icount_loop ${CMAKE_CURRENT_LIST_DIR}/qemu_icount_loop.cpp)
  target_link_options(omav_qemu_icount_loop PRIVATE -static)
  add_test(NAME tools_qemu_icount COMMAND ${CMAKE_CURRENT_LIST_DIR}/qemu_icount_test.sh
                                          ${PROJECT_SOURCE_DIR}/tools/qemu-icount $<TARGET_FILE:omav_qemu_icount_loop>)
  set_tests_properties(tools_qemu_icount PROPERTIES LABELS "unit" TIMEOUT 120)
endif()
