# Layering (issue 11 item 5): tools/check-layering scans every #include of the tree and fails
# on an include across the layers (rules in the script's header). In the default run (label
# unit and layering). The negative test runs it on a fixture tree with one violation per rule
# and requires exit 1 and exactly the report in expected.txt.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering_includes
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-layering --root ${PROJECT_SOURCE_DIR})
add_test(NAME layering_fixture_fails
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_fixture.sh ${PROJECT_SOURCE_DIR}/tools/check-layering
                 ${CMAKE_CURRENT_LIST_DIR}/fixture ${CMAKE_CURRENT_LIST_DIR}/expected.txt)
set_tests_properties(layering_includes layering_fixture_fails PROPERTIES LABELS "unit;layering" TIMEOUT 60)
