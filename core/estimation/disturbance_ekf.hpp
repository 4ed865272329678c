#pragma once
// Disturbance observer of paper section III-C: an error-state (multiplicative) EKF on
//   x̂ = [p_W, v_B, q_WB, w_B, Δf_W, Δτ_B]                                   (eq. 16)
// with the rigid-body model of eq. (4)-(5) as process model, the commanded body wrench
// u = [f_B, τ_B] as input and constant disturbances driven by process noise (eq. 17):
//   Δḟ_W = w_Δf,  Δτ̇_B = w_Δτ.
// Measurements are pose [p_W, q] and twist [v_B, w_B] (eq. 18-19), fused separately, each with
// its own noise, whenever they arrive; between them the filter only predicts.
//
// Error state (18): δx = [δp_W, δv_B, δθ, δw_B, δΔf_W, δΔτ_B], attitude as a body-frame
// rotation vector, q = q̂ ⊗ Exp(δθ), so the attitude covariance is 3×3.
// Prediction: RK4 of eq. (4)-(5) with the wrench and disturbances held; the transition matrix F
// is the RK4 scheme applied to the variational equation δẋ = A(x) δx at the same stages, so it
// is the Jacobian of the discrete model itself. Process noise: Q_d = ∫₀^dt e^{As} Q_c e^{Aᵀs} ds
// expanded to third order in dt (exact for the model's integrator chains).
// Update: chi-square gate on the 6-dof normalised innovation, Joseph form, attitude reset;
// gate lock-out recovery after gate_recovery_samples consecutive rejections (ekf_params.hpp).
// Tuning knob: DisturbanceEkfParams::disturbance_time_constant_s, see ekf_params.hpp.
//
// Actuator dynamics (issue 16, DisturbanceEkfParams::actuator_time_constant_s τ_a > 0): the
// wrench acting on the body is not the input u but a lagged copy u_a, u̇_a = (u − u_a)/τ_a
// (the rotor-speed and servo first-order lags; thrust ∝ ω² lags like ω to first order).
// u_a is a deterministic function of the inputs, so it is propagated outside the error state:
// over a sub-step h with u held, u_a(h) = u + (u_a(0) − u) e^{−h/τ_a} exactly, and the RK4
// step uses its mean over the sub-step, ū_a = u + (u_a(0) − u) (τ_a/h)(1 − e^{−h/τ_a}). With
// τ_a = 0 the filter is the paper's (u acts at once). Servo slew-rate limits are not modelled.
//
// predict()/update_*() are noexcept, never allocate, never block; fixed-size Eigen only.
// Not thread-safe: one owner (the 200 Hz allocation step) calls everything.
#include <Eigen/Core>
#include <cstdint>

#include "core/estimation/ekf_params.hpp"
#include "core/model/rigid_body.hpp"

namespace omav {

inline constexpr int kEkfDim = 18;
using Vec18 = Eigen::Matrix<double, kEkfDim, 1>;
using Mat18 = Eigen::Matrix<double, kEkfDim, kEkfDim>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Offsets of the blocks of the error state / covariance.
struct EkfIdx {
  static constexpr int kP = 0, kV = 3, kTh = 6, kW = 9, kDf = 12, kDt = 15;
};

/// Nominal state of the filter (eq. 16).
struct EkfNominal {
  RigidBodyState x;  // p_W, v_B, q_WB, w_B
  Disturbance d;     // Δf_W, Δτ_B
};

/// x ⊞ δx: additive for vectors, q ⊗ Exp(δθ) for the attitude.
EkfNominal ekf_boxplus(const EkfNominal& x, const Vec18& dx) noexcept;
/// a ⊟ b: the δx with b ⊞ δx = a (attitude: Log(q_b⁻¹ ⊗ q_a)).
Vec18 ekf_boxminus(const EkfNominal& a, const EkfNominal& b) noexcept;

/// Continuous error-state Jacobian A = ∂δẋ/∂δx of eq. (4)-(5), (17) at x.
Mat18 ekf_error_jacobian(const RigidBodyParams& P, const EkfNominal& x) noexcept;

/// One discrete process step (RK4, length dt, wrench held) of eq. (4)-(5), (17); writes the
/// transition matrix F = ∂(x_{k+1} ⊟ x̂_{k+1})/∂δx_k if F is non-null.
EkfNominal ekf_process_step(const RigidBodyParams& P, const EkfNominal& x, const Wrench& w_B,
                            double dt_s, Mat18* F) noexcept;

enum class EkfUpdateResult : std::uint8_t {
  kAccepted = 0,
  kRejectedGate,     // normalised innovation above the chi-square gate (outlier)
  kAcceptedRecovery, // fused without the gate during a lock-out recovery
  kRejectedNaN,      // non-finite measurement
  kRejectedNumeric,  // innovation covariance not PD or the update produced a non-finite state
};

struct EkfCounters {
  std::uint64_t predictions{0};       // predict() calls that propagated
  std::uint64_t predictions_only{0};  // of those, ones with no measurement fused since the
                                      // previous predict() (the first after reset() excluded)
  std::uint64_t accepted{0};          // pose and twist updates fused
  std::uint64_t rejected_gate{0};
  std::uint64_t gate_recoveries{0};   // lock-outs detected (covariance re-inflated)
  std::uint64_t accepted_recovery{0}; // samples fused ungated during a recovery
  std::uint64_t rejected_nan{0};
  std::uint64_t rejected_numeric{0};
  std::uint64_t rejected_input{0};    // non-finite wrench (last good one used) or bad dt
  std::uint64_t resyncs{0};           // resync() after a gap in the samples
};

class DisturbanceEkf {
 public:
  /// Configuration time: derives Q_c, R and the gate threshold from the parameters.
  DisturbanceEkf(const RigidBodyParams& model, const DisturbanceEkfParams& params) noexcept;

  /// Start from state x0 and disturbance d0 with the initial covariance of the parameters.
  void reset(const RigidBodyState& x0, const Disturbance& d0 = {}) noexcept;
  /// After a gap in the samples (a frozen CPU, a dropped link) the prediction across it is
  /// not trusted (the filter has no actuator dynamics): take the kinematic state from the
  /// sample, put its covariance back to the prior, drop its correlation with the
  /// disturbances, and keep the disturbance estimate and its covariance; the next samples
  /// are fused ungated until one passes the gate (as after a lock-out). false (nothing
  /// changed, counted as NaN) if the sample is not finite.
  bool resync(const RigidBodyState& x) noexcept;

  /// Propagate by dt_s with the body wrench w_cmd_B held (the wrench commanded to the
  /// allocation over that interval). dt > 10 ms is split in sub-steps; dt ≤ 0, non-finite or
  /// > 0.5 s is refused (counted). noexcept, no heap, no blocking.
  void predict(const Wrench& w_cmd_B, double dt_s) noexcept;

  /// Fuse a pose sample (eq. 18-19, pose rows). noexcept, no heap, no blocking.
  EkfUpdateResult update_pose(const Vec3& p_W_m, const Quat& q_WB) noexcept;
  /// Fuse a twist sample (eq. 18-19, twist rows). noexcept, no heap, no blocking.
  EkfUpdateResult update_twist(const Vec3& v_B_m_s, const Vec3& w_B_rad_s) noexcept;

  const EkfNominal& nominal() const noexcept { return x_; }
  /// The wrench the model applies to the body now: u_a (τ_a > 0) or the last input.
  const Wrench& acting_wrench() const noexcept { return w_act_; }
  const RigidBodyState& state() const noexcept { return x_.x; }
  /// The estimate the NMPC takes as its disturbance parameters (eq. 11).
  const Disturbance& disturbance() const noexcept { return x_.d; }
  const Mat18& covariance() const noexcept { return P_; }
  const EkfCounters& counters() const noexcept { return counters_; }
  /// Normalised innovation squared of the last pose / twist sample (accepted or not).
  double last_nis_pose() const noexcept { return nis_pose_; }
  double last_nis_twist() const noexcept { return nis_twist_; }
  double gate_threshold() const noexcept { return gate_; }
  const Mat18& process_noise_psd() const noexcept { return Qc_; }
  const DisturbanceEkfParams& params() const noexcept { return params_; }
  const RigidBodyParams& model() const noexcept { return model_; }

 private:
  // Generic 6-row update selecting the 3-blocks at offsets i0 and i1.
  struct Channel {
    int consecutive_rejections{0};
    bool recovering{false};
  };
  EkfUpdateResult update6(const Vec6& r, int i0, int i1, const Mat6& R, double& nis,
                          Channel& ch) noexcept;

  RigidBodyParams model_;
  DisturbanceEkfParams params_;
  Mat18 Qc_{Mat18::Zero()};
  Mat6 R_pose_{Mat6::Zero()};
  Mat6 R_twist_{Mat6::Zero()};
  double gate_{0.0};

  EkfNominal x_;
  Mat18 P_{Mat18::Identity()};
  Wrench last_wrench_;
  Wrench w_act_;  // u_a: the lagged wrench acting on the body (= last_wrench_ without the lag)
  bool measured_since_predict_{false};
  double nis_pose_{0.0};
  double nis_twist_{0.0};
  Channel pose_ch_;
  Channel twist_ch_;
  Vec18 prior_var_{Vec18::Zero()};
  EkfCounters counters_;
};

}  // namespace omav
