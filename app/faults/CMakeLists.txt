# The fault vocabulary shared by omav_sim and omav_fc (--fault) and its injectors.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_faults STATIC ${_srcs})
target_include_directories(omav_faults PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_faults PUBLIC omav_core omav_hal)
omav_strict_warnings(omav_faults)
target_link_libraries(omav_app_libs INTERFACE omav_faults)
