# app: binaries, threads, configuration parsing. Each subfolder with a CMakeLists.txt is added.

# Everything app-level code and its tests link; subfolders append with
# target_link_libraries(omav_app_libs INTERFACE ...).
add_library(omav_app_libs INTERFACE)
target_link_libraries(omav_app_libs INTERFACE omav_config omav_core omav_hal omav_sim_hal omav_drivers)

file(GLOB _subs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(_s ${_subs})
  get_filename_component(_d ${_s} DIRECTORY)
  add_subdirectory(${_d})
endforeach()
