# drivers/dds: the second process of the wire tests (dds_wire_test.cpp starts it).
if(TARGET omav_dds)
  add_executable(omav_dds_peer ${CMAKE_CURRENT_LIST_DIR}/dds_peer.cpp)
  target_link_libraries(omav_dds_peer PRIVATE omav_dds)
  target_include_directories(omav_dds_peer PRIVATE ${PROJECT_SOURCE_DIR})
  omav_strict_warnings(omav_dds_peer)
  add_dependencies(drivers_dds_dds_wire_test omav_dds_peer)
  target_compile_definitions(drivers_dds_dds_wire_test PRIVATE
                             OMAV_DDS_PEER="$<TARGET_FILE:omav_dds_peer>")
  # The ROS 2 side of tools/omav jitter --dds: subscribes to every topic omav_fc publishes.
  add_executable(omav_dds_listen ${CMAKE_CURRENT_LIST_DIR}/dds_listen.cpp)
  target_link_libraries(omav_dds_listen PRIVATE omav_dds)
  target_include_directories(omav_dds_listen PRIVATE ${PROJECT_SOURCE_DIR})
  omav_strict_warnings(omav_dds_listen)
endif()
