# omav_compose: the composition layer between configuration and flight stack: builds the
# controllers omav_flight runs from the parsed YAML (omav_flight itself links only core + hal).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_compose STATIC ${_srcs})
target_include_directories(omav_compose PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_compose PUBLIC omav_config omav_flight omav_runtime omav_core)
omav_strict_warnings(omav_compose)
target_link_libraries(omav_app_libs INTERFACE omav_compose)
