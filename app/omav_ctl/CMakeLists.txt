# omav_ctl: the operator's command-line client of omav_fc's command socket (issue 12).
add_executable(omav_ctl main.cpp)
target_link_libraries(omav_ctl PRIVATE omav_ops omav_config)
omav_strict_warnings(omav_ctl)
