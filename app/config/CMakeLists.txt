find_package(yaml-cpp REQUIRED)
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_config STATIC ${_srcs})
target_include_directories(omav_config PUBLIC ${PROJECT_SOURCE_DIR})
# app/config parses into core, drivers/can_hal (CanActuatorParams) and sim_hal (PlantParams) types.
target_link_libraries(omav_config PUBLIC omav_core_model omav_core_allocation omav_core_control omav_core_reference
                                         omav_core_estimation omav_core_nmpc omav_drivers omav_sim_hal yaml-cpp)
omav_strict_warnings(omav_config)
