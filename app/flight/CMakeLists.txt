# The flight stack: the control and allocation steps both omav_sim and omav_fc run.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_flight STATIC ${_srcs})
target_include_directories(omav_flight PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_flight PUBLIC omav_core omav_hal)
omav_strict_warnings(omav_flight)
target_link_libraries(omav_app_libs INTERFACE omav_flight)
