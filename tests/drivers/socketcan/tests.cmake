# SocketCAN driver on a real kernel CAN stack (host vcan or UML via tools/vcan-run): filters,
# kernel timestamps, receive-overflow counting, link down/up and interface recreation.
add_executable(socketcan_hil ${CMAKE_CURRENT_LIST_DIR}/socketcan_hil.cpp)
target_link_libraries(socketcan_hil PRIVATE omav_drivers omav_test_support omav_heap_hook GTest::gtest_main Threads::Threads)
omav_test_warnings(socketcan_hil)
add_test(NAME drivers_socketcan_hil
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-run $<TARGET_FILE:socketcan_hil>)
set_tests_properties(drivers_socketcan_hil PROPERTIES LABELS "hil" TIMEOUT 180
                     ENVIRONMENT "OMAV_VCAN_TIMEOUT=150")
