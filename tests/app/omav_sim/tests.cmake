# The CLI tests run the omav_sim binary.
add_dependencies(app_omav_sim_sim_runner_test omav_sim)
