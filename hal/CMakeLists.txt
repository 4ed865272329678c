# hal: interfaces and plain data between the controller and the world.
omav_glob_library(omav_hal ${CMAKE_CURRENT_SOURCE_DIR} DEPS omav_core_model omav_core_allocation)
