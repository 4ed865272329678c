# omav_can bus tool: encode/decode round trips and error reports through the binary.
add_test(NAME drivers_omav_can_cli
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/omav_can_cli_test.sh $<TARGET_FILE:omav_can>)
set_tests_properties(drivers_omav_can_cli PROPERTIES LABELS "unit;tool")
