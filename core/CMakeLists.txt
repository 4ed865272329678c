# core: algorithms only. Eigen and the C++ standard library; no OS calls, no I/O.
# One library per subfolder (so a folder's tests build without the others), and omav_core,
# the whole of core, for everything above it.
set(OMAV_CORE_DEPS_model "")
set(OMAV_CORE_DEPS_allocation omav_core_model)
set(OMAV_CORE_DEPS_reference omav_core_model)
set(OMAV_CORE_DEPS_control omav_core_model omav_core_reference)
set(OMAV_CORE_DEPS_qp "")
set(OMAV_CORE_DEPS_estimation omav_core_model)
set(OMAV_CORE_DEPS_nmpc omav_core_model omav_core_reference omav_core_control omav_core_qp omav_core_allocation)

add_library(omav_core INTERFACE)
target_include_directories(omav_core INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_core INTERFACE Eigen3::Eigen)

file(GLOB _subdirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_subdirs})
  if(IS_DIRECTORY ${_d})
    get_filename_component(_sub ${_d} NAME)
    if(_sub STREQUAL "math")  # header-only helpers, part of omav_core_model
      continue()
    endif()
    if(NOT DEFINED OMAV_CORE_DEPS_${_sub})
      set(OMAV_CORE_DEPS_${_sub} omav_core_model)
    endif()
    omav_glob_library(omav_core_${_sub} ${_d} DEPS Eigen3::Eigen ${OMAV_CORE_DEPS_${_sub}})
    target_link_libraries(omav_core INTERFACE omav_core_${_sub})
  endif()
endforeach()
