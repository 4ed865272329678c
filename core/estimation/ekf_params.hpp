#pragma once
// Tunable numbers of the disturbance EKF (paper section III-C), parsed from the `ekf:` section
// of config/omav.yaml by app/config/ekf_config. Plain data; the defaults are the shipped tuning.
//
// The one response knob is `disturbance_time_constant_s` (τ_d): the time constant of the
// slowest mode of the filter's velocity→disturbance loop (and rate→torque loop), per axis. The
// disturbance random-walk PSDs of eq. (17) are derived from it in closed form
// (disturbance_tuning.hpp), given the white model noise and the measurement noise
// r = σ² / f_meas:
//     Q_Δf = m² q_Δa(τ_d, q_a, σ_v²/f) I    (N²/s, world)
//     Q_Δτ = q_Δα(τ_d, q_α, σ_ω²/f) J Jᵀ    (N²m²/s, body)
// Smaller τ_d: faster disturbance estimate, noisier. Larger τ_d: smoother, slower. Position
// measurements make the real filter somewhat faster than τ_d; tools/ekf_sweep measures the
// actual step-convergence time and estimate noise versus τ_d.

namespace omav {

struct DisturbanceEkfParams {
  // Process noise: square roots of continuous white-noise PSDs on the derivatives.
  double accel_noise_m_s2_rt_s{0.01};         // unmodelled body acceleration, (m/s²)/√Hz
  double ang_accel_noise_rad_s2_rt_s{0.02};    // unmodelled body angular accel., (rad/s²)/√Hz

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
  // Gate lock-out recovery: after this many CONSECUTIVE gate rejections of one channel (pose or
  // twist) the filter assumes its own state, not the sensor, is wrong (e.g. a disturbance step
  // the random-walk model could not follow): it re-inflates the covariance of that channel's
  // states and of the disturbances by the initial prior and fuses that channel without the
  // gate until a sample passes the gate again. Isolated outliers are still rejected.
  int gate_recovery_samples{5};

  // Actuator dynamics in the process model (issue 16): 0 = none (the paper's filter: the
  // allocation's wrench acts at once). > 0: the wrench acting on the body follows the
  // allocation's wrench through a first-order lag of this time constant (the rotor-speed and
  // servo lags; config ekf.observer: actuator_lag), see disturbance_ekf.hpp.
  double actuator_time_constant_s{0.0};

  // A state measurement older than this (relative to the filter time) is late: prediction only.
  double max_measurement_age_s{0.05};

  // Initial standard deviations (per axis) used by reset().
  double init_position_std_m{0.01};
  double init_velocity_std_m_s{0.05};
  double init_attitude_std_rad{1.0 * 0.017453292519943295};
  double init_rate_std_rad_s{0.02};
  double init_force_std_N{1.0};
  double init_torque_std_Nm{0.2};
};

}  // namespace omav
