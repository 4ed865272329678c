# omav_can: DroneCAN bus tool (encode / decode / monitor). CLI11 is header-only.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_library(omav_can_text STATIC can_text.cpp)
target_include_directories(omav_can_text PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_can_text PUBLIC omav_drivers)
omav_strict_warnings(omav_can_text)
add_executable(omav_can main.cpp)
target_include_directories(omav_can SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(omav_can PRIVATE omav_can_text omav_drivers)
