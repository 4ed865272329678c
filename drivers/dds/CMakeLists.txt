# omav_dds: ROS 2 on the wire through Eclipse Cyclone DDS 0.10 (docs/ros2-wire.md).
#   omav_ros2_types  the IDL of idl/<pkg>/msg/<Name>.idl compiled by idlc into C (in the build
#                    tree: regenerated whenever an .idl changes; nothing generated is committed)
#   omav_dds         the participant, the endpoints and the conversions (*.cpp of this folder)
# Generated headers are included with <...> (<nav_msgs/msg/Odometry.h>): they are not files
# of the source tree, which tools/check-layering requires of quoted includes.
enable_language(C)
find_package(CycloneDDS 0.10 REQUIRED)

set(_idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/idl)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2_types)
file(GLOB_RECURSE _idls CONFIGURE_DEPENDS ${_idl_dir}/*.idl)
if(CMAKE_CROSSCOMPILING OR NOT TARGET CycloneDDS::idlc)
  find_program(OMAV_IDLC idlc NO_CMAKE_FIND_ROOT_PATH REQUIRED)
else()
  set(OMAV_IDLC CycloneDDS::idlc)
endif()
set(_gen_srcs "")
foreach(_idl ${_idls})
  file(RELATIVE_PATH _rel ${_idl_dir} ${_idl})
  string(REGEX REPLACE "\\.idl$" "" _stem ${_rel})
  set(_out ${_gen_dir}/${_stem}.c ${_gen_dir}/${_stem}.h)
  # -x final: ROS 2 types are final (plain CDR, XCDR1). -t: no XTypes type information,
  # endpoints match by type name as rmw_cyclonedds_cpp's do.
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${OMAV_IDLC} -x final -t -b ${_idl_dir} -I ${_idl_dir} -o ${_gen_dir} ${_idl}
    DEPENDS ${_idls}
    COMMENT "idlc ${_rel}"
    VERBATIM)
  list(APPEND _gen_srcs ${_gen_dir}/${_stem}.c)
endforeach()
add_library(omav_ros2_types STATIC ${_gen_srcs})
target_include_directories(omav_ros2_types SYSTEM PUBLIC ${_gen_dir})
target_link_libraries(omav_ros2_types PUBLIC CycloneDDS::ddsc)

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_dds STATIC ${_srcs})
target_include_directories(omav_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_dds PUBLIC omav_hal omav_core omav_drivers omav_ros2_types CycloneDDS::ddsc
                      Threads::Threads)
# The loopback-only configuration the tests and tools set as CYCLONEDDS_URI (dds_loopback.hpp).
target_compile_definitions(omav_dds PUBLIC
  OMAV_DDS_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml")
omav_strict_warnings(omav_dds)
