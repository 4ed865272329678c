# omav_fc end-to-end tests run the real binaries (omav_fc, and omav_sim for the RMSE
# comparison); make sure they are built first.
if(TARGET app_runtime_omav_fc_omav_fc_test)
  add_dependencies(app_runtime_omav_fc_omav_fc_test omav_fc omav_sim)
endif()
# The command-mode tests also run omav_ctl (and omav_sim to export the figure eight).
if(TARGET app_runtime_omav_fc_omav_fc_operator_test)
  add_dependencies(app_runtime_omav_fc_omav_fc_operator_test omav_fc omav_ctl omav_sim)
endif()
