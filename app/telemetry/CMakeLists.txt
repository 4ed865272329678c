# Run logs and metrics shared by omav_sim and omav_fc.
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_telemetry STATIC ${_srcs})
target_include_directories(omav_telemetry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_telemetry PUBLIC omav_core_model omav_core_allocation omav_hal nlohmann_json::nlohmann_json Threads::Threads)
omav_strict_warnings(omav_telemetry)
target_link_libraries(omav_app_libs INTERFACE omav_telemetry)
