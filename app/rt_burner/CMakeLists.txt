# omav_rt_burner: a periodic compute load for tools/omav-jitter's matched-load comparison.
add_executable(omav_rt_burner main.cpp)
target_link_libraries(omav_rt_burner PRIVATE omav_runtime)
omav_strict_warnings(omav_rt_burner)
