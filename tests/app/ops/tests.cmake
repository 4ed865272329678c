# The operator-interface tests run the omav_ctl binary.
add_dependencies(app_ops_operator_server_test omav_ctl)
