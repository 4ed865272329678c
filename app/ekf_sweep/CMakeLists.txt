# ekf_sweep: disturbance-step convergence time vs estimate noise over the EKF's response knob
# (tools/ekf_sweep runs it and plots). Closed-loop hover harness in sim_hal/hover/hover_sim.hpp.
add_executable(ekf_sweep main.cpp)
target_link_libraries(ekf_sweep PRIVATE omav_core omav_sim_hal_hover)
omav_strict_warnings(ekf_sweep)
