# tools/plot (a script for people): its geodesic attitude error against an independent
# quaternion computation and an end-to-end run on a synthetic log folder. Default run.
# Run with the interpreter of tools/plot's shebang (Debian's, with python3-matplotlib from
# tools/omav's package list), not whichever python3 CMake finds first.
add_test(NAME tools_plot COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/plot_test.py)
set_tests_properties(tools_plot PROPERTIES LABELS "unit" TIMEOUT 120)
