# sim_hal: the simulated plant and the hal adapters that expose it (programs live in app/).
omav_glob_library(omav_sim_hal ${CMAKE_CURRENT_SOURCE_DIR} DEPS omav_hal omav_core_model omav_core_allocation)
# The EKF's closed-loop hover harness (header-only, core only): app/ekf_sweep and the core
# estimation tests both use it.
add_library(omav_sim_hal_hover INTERFACE)
target_include_directories(omav_sim_hal_hover INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_sim_hal_hover INTERFACE omav_core_estimation)
