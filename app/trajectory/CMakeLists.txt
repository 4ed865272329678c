# omav_trajectory: trajectory files (docs/trajectory-format.md): the CSV parser and its
# validation (format, then dynamic feasibility against the NMPC bounds), the scenario built
# from a file (omav_sim / omav_fc --trajectory) and the exporter of built-in scenarios.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_trajectory STATIC ${_srcs})
target_include_directories(omav_trajectory PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_trajectory PUBLIC omav_config omav_core_reference omav_core_nmpc omav_core_model)
omav_strict_warnings(omav_trajectory)
target_link_libraries(omav_app_libs INTERFACE omav_trajectory)
