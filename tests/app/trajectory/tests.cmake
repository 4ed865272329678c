# The acceptance test runs omav_sim (export, then fly the file and the analytic scenario) and
# omav_fc (refuses a bad file before arming).
find_package(nlohmann_json REQUIRED)
add_dependencies(app_trajectory_trajectory_acceptance_test omav_sim omav_fc)
target_link_libraries(app_trajectory_trajectory_acceptance_test PRIVATE nlohmann_json::nlohmann_json)
