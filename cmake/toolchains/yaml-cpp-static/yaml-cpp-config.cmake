# find_package(yaml-cpp) for cross builds: imports the target's static libyaml-cpp.a
# (Debian's libyaml-cpp-dev ships it) so the onboard binary does not need libyaml-cpp.so.
# Selected by cmake/toolchains/aarch64-linux-gnu.cmake via yaml-cpp_DIR.
set(yaml-cpp_VERSION 0.7.0)
if(NOT TARGET yaml-cpp)
  find_library(OMAV_YAML_CPP_STATIC_LIB NAMES libyaml-cpp.a)
  find_path(OMAV_YAML_CPP_INCLUDE_DIR NAMES yaml-cpp/yaml.h)
  if(NOT OMAV_YAML_CPP_STATIC_LIB OR NOT OMAV_YAML_CPP_INCLUDE_DIR)
    set(yaml-cpp_FOUND FALSE)
    set(yaml-cpp_NOT_FOUND_MESSAGE
        "target libyaml-cpp.a / yaml-cpp/yaml.h not found under CMAKE_FIND_ROOT_PATH "
        "(${CMAKE_FIND_ROOT_PATH}); run tools/omav cross, or unpack libyaml-cpp-dev:arm64")
    return()
  endif()
  add_library(yaml-cpp STATIC IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES
    IMPORTED_LOCATION "${OMAV_YAML_CPP_STATIC_LIB}"
    INTERFACE_INCLUDE_DIRECTORIES "${OMAV_YAML_CPP_INCLUDE_DIR}")
endif()
set(YAML_CPP_LIBRARIES yaml-cpp)
set(YAML_CPP_INCLUDE_DIR "${OMAV_YAML_CPP_INCLUDE_DIR}")
set(yaml-cpp_FOUND TRUE)
