# can_plant_emulator: the ESCs, servos and plant on the far side of the CAN bus (issue 6); a
# program, so it lives in app/ (it reads the config through omav_config).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_executable(can_plant_emulator main.cpp)
target_include_directories(can_plant_emulator SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
target_compile_definitions(can_plant_emulator PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(can_plant_emulator PRIVATE omav_config omav_runtime omav_sim_hal omav_drivers)
omav_strict_warnings(can_plant_emulator)
