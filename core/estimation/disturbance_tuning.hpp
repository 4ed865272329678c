#pragma once
// The EKF's response knob → disturbance process noise (eq. 17), per axis, in closed form.
//
// Per axis the velocity→disturbance part of the filter is the 2-state model
//   v̇ = a_Δ + w_a (PSD q_a),  ȧ_Δ = w_Δ (PSD q_Δ),  y = v + n (PSD r = σ_v² / f_meas).
// Its steady-state (continuous Riccati) Kalman filter has the closed-loop polynomial
//   s² + α s + u,   u = √(q_Δ / r),   α = √(2u + c),   c = q_a / r.
// We choose u so that the SLOWEST closed-loop mode has time constant τ (σ = 1/τ):
//   underdamped  (σ² ≥ c/2):  Re(s) = −α/2 = −σ        ⇒ u = (4σ² − c) / 2
//   overdamped   (σ² < c/2):  slow root (α − √(c−2u))/2 = σ ⇒ u = σ √(c − σ²)
// (both give u = c/2 at σ² = c/2), and q_Δ = r u². Position measurements make the real filter
// somewhat faster; tools/ekf_sweep measures it. noexcept; called at configuration time.

namespace omav {

/// Disturbance random-walk PSD q_Δ (acceleration units²/s) that gives the velocity-measured
/// filter a slowest mode of time constant tau_s, for white model noise PSD q_white and
/// measurement noise PSD r_meas (both > 0 or q_white = 0).
double disturbance_psd_for_time_constant(double tau_s, double q_white, double r_meas) noexcept;

}  // namespace omav
