#pragma once
// Closed-loop hover harness for the disturbance EKF (tests in tests/core/estimation and the
// tools/ekf_sweep program). Not flight code: it allocates freely and uses <random>.
// In sim_hal (a simulated plant, core-only dependencies, header-only library omav_sim_hal_hover)
// because both app/ekf_sweep and tests/core/estimation use it: app/ may not include tests/,
// and core tests include no app/.
//
// Loop, as in the flight stack (app/flight): at every 200 Hz allocation step the EKF predicts
// with the wrench commanded over the last step; every `meas_every` steps it fuses a noisy pose
// and twist of the true plant; every `ctrl_every` steps a PD hover controller with disturbance
// feed-forward computes the wrench from the EKF estimate. The true plant is rigid_body_rk4 with
// the TRUE mass (mass_factor × model mass) and the true external disturbance.
//
// Effective disturbance (what a consistent EKF with the MODEL mass m must estimate), derived
// from eq. (4) with true mass m_t: the true plant has
//   v̇_B = f_B/m_t + Rᵀ Δf_W/m_t − w×v + Rᵀg,  the model  v̇_B = f_B/m + Rᵀ Δf̂_W/m − w×v + Rᵀg,
// so equal accelerations need  Δf̂_W = (m/m_t) Δf_W + (m/m_t − 1) R f_B     (torque: Δτ̂ = Δτ,
// the inertia being exact). At hover R f_B = m_t g e_z − Δf_W, hence Δf̂_W = Δf_W − (m_t − m) g e_z.
#include <Eigen/Cholesky>
#include <cmath>
#include <cstdint>
#include <random>

#include "core/estimation/disturbance_ekf.hpp"

namespace omav::ekfsim {

struct HoverSimConfig {
  RigidBodyParams model;           // the controller's/EKF's model
  double mass_factor{1.0};         // true mass = mass_factor · model.mass_kg
  Disturbance d_true;              // true external disturbance (Δf_W, Δτ_B)
  DisturbanceEkfParams ekf;        // filter tuning; the sensor uses the same noise levels
  double dt_s{0.005};              // allocation / prediction step (200 Hz)
  int meas_every{1};               // state measurement every step (200 Hz, as sim.state_rate_hz)
  int ctrl_every{2};               // controller every 2 steps (100 Hz)
  double sensor_noise_scale{1.0};  // sensor noise = scale × the filter's assumed noise
  bool truth_process_noise{false}; // inject the filter's Q_c into the truth (consistency runs)
  bool truth_from_prior{false};    // draw the initial truth from the filter's prior (x̂0, P0)
  std::uint64_t seed{1};
};

class HoverSim {
 public:
  explicit HoverSim(const HoverSimConfig& c)
      : c_(c), ekf_(c.model, c.ekf), rng_(c.seed) {
    true_params_ = c.model;
    true_params_.mass_kg = c.mass_factor * c.model.mass_kg;
    ekf_.reset(RigidBodyState{}, Disturbance{});
    truth_.d = c.d_true;
    if (c.truth_from_prior) {
      const Eigen::LLT<Mat18> llt(ekf_.covariance());
      Vec18 n;
      for (int i = 0; i < kEkfDim; ++i) n(i) = gauss();
      const EkfNominal sampled = ekf_boxplus(ekf_.nominal(), llt.matrixL() * n);
      truth_.x = sampled.x;
      truth_.d.df_W_N += sampled.d.df_W_N;
      truth_.d.dtau_B_Nm += sampled.d.dtau_B_Nm;
    }
    w_cmd_ = hover_wrench(c.model, Quat::Identity());
    // Q_c is block diagonal with zero p and θ blocks: factor the non-zero 3×3 blocks.
    Qc_chol_.setZero();
    for (const int b : {EkfIdx::kV, EkfIdx::kW, EkfIdx::kDf, EkfIdx::kDt}) {
      const Mat3 Qb = ekf_.process_noise_psd().block<3, 3>(b, b);
      Qc_chol_.block<3, 3>(b, b) = Eigen::LLT<Mat3>(Qb).matrixL();
    }
  }

  /// One 200 Hz step: truth advances with the held wrench; then predict / measure / control.
  void step() {
    const double dt = c_.dt_s;
    // Truth over [t, t+dt] with the wrench commanded at t (plus process noise if enabled).
    Wrench w_true = w_cmd_;
    if (c_.truth_process_noise) {
      // Continuous white noise of PSD Q_c, approximated on kNoiseSub sub-steps (1 ms, the
      // simulator's physics rate): piecewise-constant samples of variance Q_c / h_sub.
      constexpr int kNoiseSub = 5;
      const double hs = dt / kNoiseSub;
      for (int j = 0; j < kNoiseSub; ++j) {
        Vec18 n;
        for (int i = 0; i < kEkfDim; ++i) n(i) = gauss();
        const Vec18 wn = Qc_chol_ * n;
        Wrench wj = w_true;
        wj.f_B_N += true_params_.mass_kg * wn.segment<3>(EkfIdx::kV) / std::sqrt(hs);
        wj.tau_B_Nm += true_params_.J_B_kg_m2 * wn.segment<3>(EkfIdx::kW) / std::sqrt(hs);
        // Random walk of the disturbances (eq. 17): half of the sub-step's increment before
        // the plant step, half after (the blocks of wn used here are independent of kV, kW).
        const Vec18 wd = wn * std::sqrt(hs / 2.0);
        Vec18 n2;
        for (int i = 0; i < kEkfDim; ++i) n2(i) = gauss();
        const Vec18 wd2 = Qc_chol_ * n2 * std::sqrt(hs / 2.0);
        truth_.d.df_W_N += wd.segment<3>(EkfIdx::kDf);
        truth_.d.dtau_B_Nm += wd.segment<3>(EkfIdx::kDt);
        truth_.x = rigid_body_rk4(true_params_, truth_.x, wj, truth_.d, hs);
        truth_.d.df_W_N += wd2.segment<3>(EkfIdx::kDf);
        truth_.d.dtau_B_Nm += wd2.segment<3>(EkfIdx::kDt);
      }
    } else {
      truth_.x = rigid_body_rk4(true_params_, truth_.x, w_true, truth_.d, dt);
    }
    ++k_;
    // EKF: predict over the same interval with the commanded wrench (what the stack knows).
    ekf_.predict(w_cmd_, dt);
    measured_ = (k_ % c_.meas_every) == 0;
    if (measured_) measure();
    if ((k_ % c_.ctrl_every) == 0) control();
  }

  double t_s() const { return static_cast<double>(k_) * c_.dt_s; }
  const DisturbanceEkf& ekf() const { return ekf_; }
  DisturbanceEkf& ekf() { return ekf_; }
  const EkfNominal& truth() const { return truth_; }
  /// Change the true external disturbance (disturbance step for the sweep).
  void set_true_disturbance(const Disturbance& d) { truth_.d = d; }
  const Wrench& commanded() const { return w_cmd_; }

  /// True effective disturbance for the model mass (see header comment).
  Disturbance effective_disturbance() const {
    const double r = c_.model.mass_kg / true_params_.mass_kg;
    Disturbance d;
    d.df_W_N = r * truth_.d.df_W_N + (r - 1.0) * (truth_.x.q_WB * w_cmd_.f_B_N);
    d.dtau_B_Nm = truth_.d.dtau_B_Nm;
    return d;
  }

  /// Normalised estimation error squared of the full 18-dim error state.
  double nees() const {
    EkfNominal t = truth_;
    t.d = effective_disturbance();
    const Vec18 e = ekf_boxminus(t, ekf_.nominal());
    return e.dot(Eigen::LLT<Mat18>(ekf_.covariance()).solve(e));
  }

  bool measured() const { return measured_; }
  EkfUpdateResult pose_result() const { return pose_result_; }
  EkfUpdateResult twist_result() const { return twist_result_; }

  /// Corrupt the next measurement: add dp to its position, rotate it by dtheta (body), or NaN.
  void corrupt_next(const Vec3& dp_W, const Vec3& dtheta_B, bool nan_velocity) {
    corrupt_ = true;
    dp_ = dp_W;
    dth_ = dtheta_B;
    nan_ = nan_velocity;
  }

 private:
  double gauss() { return normal_(rng_); }
  Vec3 gauss3() { return Vec3(gauss(), gauss(), gauss()); }

  void measure() {
    const DisturbanceEkfParams& p = c_.ekf;
    const double k = c_.sensor_noise_scale;
    Vec3 z_p = truth_.x.p_W_m + k * p.position_std_m * gauss3();
    Quat z_q = truth_.x.q_WB * quat_exp(k * p.attitude_std_rad * gauss3());
    Vec3 z_v = truth_.x.v_B_m_s + k * p.velocity_std_m_s * gauss3();
    const Vec3 z_w = truth_.x.w_B_rad_s + k * p.rate_std_rad_s * gauss3();
    if (corrupt_) {
      z_p += dp_;
      z_q = z_q * quat_exp(dth_);
      if (nan_) z_v.x() = std::nan("");
      corrupt_ = false;
    }
    pose_result_ = ekf_.update_pose(z_p, z_q);
    twist_result_ = ekf_.update_twist(z_v, z_w);
  }

  // PD hover at the origin, identity attitude, with disturbance feed-forward from the EKF.
  void control() {
    const RigidBodyState& x = ekf_.state();
    const Disturbance& d = ekf_.disturbance();
    const double m = c_.model.mass_kg;
    const Mat3& J = c_.model.J_B_kg_m2;
    const Vec3 a_W = -4.0 * x.p_W_m - 4.0 * x.v_W_m_s() + Vec3(0.0, 0.0, c_.model.gravity_m_s2);
    const Vec3 f_W = m * a_W - d.df_W_N;
    const Vec3 alpha_B = -16.0 * quat_log(x.q_WB) - 8.0 * x.w_B_rad_s;
    w_cmd_.f_B_N = x.q_WB.conjugate() * f_W;
    w_cmd_.tau_B_Nm = J * alpha_B + x.w_B_rad_s.cross(J * x.w_B_rad_s) - d.dtau_B_Nm;
  }

  HoverSimConfig c_;
  RigidBodyParams true_params_;
  DisturbanceEkf ekf_;
  EkfNominal truth_;
  Wrench w_cmd_;
  Mat18 Qc_chol_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::int64_t k_{0};
  bool measured_{false};
  EkfUpdateResult pose_result_{EkfUpdateResult::kAccepted};
  EkfUpdateResult twist_result_{EkfUpdateResult::kAccepted};
  bool corrupt_{false};
  Vec3 dp_{Vec3::Zero()};
  Vec3 dth_{Vec3::Zero()};
  bool nan_{false};
};

}  // namespace omav::ekfsim
