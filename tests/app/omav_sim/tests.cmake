# The CLI tests run the omav_sim binary.
add_dependencies(app_omav_sim_sim_runner_test omav_sim)
# The config rejection tests run omav_sim and omav_fc.
add_dependencies(app_omav_sim_config_cli_test omav_sim omav_fc)
# The mission CLI tests run the omav_sim binary.
add_dependencies(app_omav_sim_mission_command_test omav_sim)
