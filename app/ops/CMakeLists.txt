# omav_ops: the operator command grammar, mission files and omav_fc's operator server
# (issue 12; docs/operator-protocol.md). Not real-time code.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_ops STATIC ${_srcs})
target_include_directories(omav_ops PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_ops PUBLIC omav_core omav_drivers)
omav_strict_warnings(omav_ops)
target_link_libraries(omav_app_libs INTERFACE omav_ops)
