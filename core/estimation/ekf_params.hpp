#pragma once
// Tunable numbers of the disturbance EKF (paper section III-C), parsed from the `ekf:` section
// of config/omav.yaml by app/config/ekf_config. Plain data; the defaults are the shipped tuning.
//
// The one response knob is `disturbance_time_constant_s` (τ_d). It sets the disturbance
// process noise of eq. (17) (a random walk, ẋ_Δ = w_Δ) so that, per axis, the steady-state
// velocity→disturbance loop of the filter has natural frequency 1/τ_d:
//     q_Δa = r_v / τ_d⁴,   r_v = σ_v² / f_meas          (acceleration units, (m/s²)²/s)
//     Q_Δf = m² q_Δa I                                   (N²/s, world frame)
//     q_Δα = r_ω / τ_d⁴,   r_ω = σ_ω² / f_meas,   Q_Δτ = J (q_Δα I) Jᵀ   (N²m²/s, body)
// Derivation: for v̇ = a_Δ + w_a, ȧ_Δ = w_Δ, y = v + n the continuous Riccati equation gives
// closed-loop poles s² + 2ζω_n s + ω_n² with ω_n = (q_Δa / r_v)^{1/4} exactly (ζ = 1/√2 when
// q_a = 0, larger otherwise). Position measurements make the real loop somewhat faster;
// tools/ekf_sweep measures the actual step-convergence time and estimate noise versus τ_d.
// Smaller τ_d: faster disturbance estimate, noisier. Larger τ_d: smoother, slower.

namespace omav {

struct DisturbanceEkfParams {
  // Process noise: square roots of continuous white-noise PSDs on the derivatives.
  double accel_noise_m_s2_rt_s{0.05};         // unmodelled body acceleration, (m/s²)/√Hz
  double ang_accel_noise_rad_s2_rt_s{0.1};    // unmodelled body angular accel., (rad/s²)/√Hz

  // Measurement noise: standard deviation of one sample, per axis (eq. 18-19). Defaults are
  // the simulated state input's (config/omav.yaml sim.noise).
  double position_std_m{0.002};              // p_W
  double attitude_std_rad{0.2 * 0.017453292519943295};  // body-frame rotation vector of q
  double velocity_std_m_s{0.02};             // v_B
  double rate_std_rad_s{0.01};               // w_B

  // The response knob (see header comment) and the measurement rate it is referred to.
  double disturbance_time_constant_s{0.25};
  double nominal_measurement_rate_hz{200.0};

  // Chi-square gate: probability of the 6-dof acceptance region for a pose or a twist
  // innovation (0.9999 → NIS threshold 27.86). Measurements outside are rejected and counted.
  double gate_probability{0.9999};

  // A state measurement older than this (relative to the filter time) is late: prediction only.
  double max_measurement_age_s{0.05};

  // Initial standard deviations (per axis) used by reset().
  double init_position_std_m{0.01};
  double init_velocity_std_m_s{0.05};
  double init_attitude_std_rad{1.0 * 0.017453292519943295};
  double init_rate_std_rad_s{0.02};
  double init_force_std_N{3.0};
  double init_torque_std_Nm{0.5};
};

}  // namespace omav
