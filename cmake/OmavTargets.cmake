# Helpers shared by every folder's CMakeLists.txt.

# Strict warnings; -Werror everywhere we own the code.
function(omav_strict_warnings target)
  get_target_property(_type ${target} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wdouble-promotion -Werror)
  # OMAV_NATIVE with GCC on an AVX-512 host: GCC 12 raises a false -Wmaybe-uninitialized
  # (_mm512_undefined_pd) and a false -Warray-bounds (a 512-bit load of a small fixed-size
  # vector that Eigen guards by size) inside avx512fintrin.h, through Eigen's packet math
  # (seen in allocator.cpp, disturbance_ekf.cpp and the QP tests). Only those two diagnostics,
  # only in that build, stay warnings instead of errors; -Werror holds for everything else.
  # OMAV_MARCH gets the same treatment: with x86-64-v3 (AVX2) GCC 12 raises the same false
  # -Warray-bounds (a 256-bit load of a 2- or 3-vector that Eigen guards by size) in the QP
  # tests.
  if((OMAV_NATIVE OR OMAV_MARCH) AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized
                                             -Wno-error=array-bounds)
  endif()
endfunction()

# A library made of every .cpp under DIR (recursively). Header-only folders give an
# INTERFACE library. Sources are globbed with CONFIGURE_DEPENDS so adding a file needs no
# CMake edit. EXCLUDE names sub-folders of DIR (relative) that are libraries of their own.
function(omav_glob_library name dir)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS;EXCLUDE" ${ARGN})
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  foreach(_ex ${ARG_EXCLUDE})
    list(FILTER _srcs EXCLUDE REGEX "^${dir}/${_ex}/")
  endforeach()
  if(_srcs)
    add_library(${name} STATIC ${_srcs})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    omav_strict_warnings(${name})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()
