# omav_fc end-to-end tests run the real binaries (omav_fc, and omav_sim for the RMSE
# comparison); make sure they are built first.
if(TARGET app_runtime_omav_fc_omav_fc_test)
  add_dependencies(app_runtime_omav_fc_omav_fc_test omav_fc omav_sim)
endif()
# The command-mode tests also run omav_ctl (and omav_sim to export the figure eight).
if(TARGET app_runtime_omav_fc_omav_fc_operator_test)
  add_dependencies(app_runtime_omav_fc_omav_fc_operator_test omav_fc omav_ctl omav_sim)
endif()
# omav_fc's operator link and trajectory slots are part of the omav_fc executable: compiled
# into their unit test too.
if(TARGET app_runtime_omav_fc_operator_link_test)
  target_sources(app_runtime_omav_fc_operator_link_test PRIVATE ${PROJECT_SOURCE_DIR}/app/omav_fc/operator_link.cpp
                                                                ${PROJECT_SOURCE_DIR}/app/omav_fc/trajectory_slot_table.cpp)
endif()
# omav_fc over ROS 2 / DDS (issue 13): the test process is the ROS 2 side (drivers/dds).
if(TARGET app_runtime_omav_fc_omav_fc_dds_test)
  add_dependencies(app_runtime_omav_fc_omav_fc_dds_test omav_fc omav_sim)
  target_link_libraries(app_runtime_omav_fc_omav_fc_dds_test PRIVATE omav_dds)
endif()
