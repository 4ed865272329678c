# omav_can bus tool: encode/decode round trips and error reports through the binary.
add_test(NAME drivers_omav_can_cli
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/omav_can_cli_test.sh $<TARGET_FILE:omav_can>)
set_tests_properties(drivers_omav_can_cli PROPERTIES LABELS "unit;tool")

# omav_can monitor on a live (virtual) CAN interface, through tools/vcan-run.
add_test(NAME drivers_omav_can_monitor_hil
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run
                 sh ${CMAKE_CURRENT_LIST_DIR}/omav_can_monitor_hil.sh $<TARGET_FILE:omav_can> vcan0)
set_tests_properties(drivers_omav_can_monitor_hil PROPERTIES LABELS "hil;tool" TIMEOUT 120
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=100")
