# core: algorithms only. Eigen and the C++ standard library; no OS calls, no I/O.
omav_glob_library(omav_core ${CMAKE_CURRENT_SOURCE_DIR} DEPS Eigen3::Eigen)
