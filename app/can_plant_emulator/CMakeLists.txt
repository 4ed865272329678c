# can_plant_emulator: the ESCs, servos and plant on the far side of the CAN bus (issue 6); a
# program, so it lives in app/ (it reads the config through omav_config). With Cyclone DDS
# (target omav_dds) it can publish the plant's state as ROS 2 odometry (--state-out dds|both,
# odometry_out.hpp; issue 13).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_executable(can_plant_emulator main.cpp odometry_out.cpp)
target_include_directories(can_plant_emulator SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
target_compile_definitions(can_plant_emulator PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(can_plant_emulator PRIVATE omav_config omav_runtime omav_sim_hal omav_drivers)
if(TARGET omav_dds)
  target_link_libraries(can_plant_emulator PRIVATE omav_dds)
  target_compile_definitions(can_plant_emulator PRIVATE OMAV_HAVE_DDS=1)
endif()
omav_strict_warnings(can_plant_emulator)
