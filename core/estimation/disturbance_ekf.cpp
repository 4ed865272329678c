#include "core/estimation/disturbance_ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/estimation/chi_square.hpp"
#include "core/estimation/disturbance_tuning.hpp"

namespace omav {

namespace {

using I = EkfIdx;
constexpr double kMaxSubstep_s = 0.01;
constexpr double kMaxDt_s = 0.5;

bool finite3(const Vec3& v) noexcept { return v.allFinite(); }

Vec13 pack(const RigidBodyState& s) noexcept { return s.packed(); }

// State of a packed RK4 stage as a nominal (quaternion normalised for the Jacobian).
EkfNominal stage(const Vec13& x, const Disturbance& d) noexcept {
  EkfNominal n;
  n.x = RigidBodyState::unpack(x);
  n.x.q_WB.normalize();
  n.d = d;
  return n;
}

}  // namespace

EkfNominal ekf_boxplus(const EkfNominal& x, const Vec18& dx) noexcept {
  EkfNominal y = x;
  y.x.p_W_m += dx.segment<3>(I::kP);
  y.x.v_B_m_s += dx.segment<3>(I::kV);
  y.x.q_WB = (x.x.q_WB * quat_exp(dx.segment<3>(I::kTh))).normalized();
  y.x.w_B_rad_s += dx.segment<3>(I::kW);
  y.d.df_W_N += dx.segment<3>(I::kDf);
  y.d.dtau_B_Nm += dx.segment<3>(I::kDt);
  return y;
}

Vec18 ekf_boxminus(const EkfNominal& a, const EkfNominal& b) noexcept {
  Vec18 dx;
  dx.segment<3>(I::kP) = a.x.p_W_m - b.x.p_W_m;
  dx.segment<3>(I::kV) = a.x.v_B_m_s - b.x.v_B_m_s;
  dx.segment<3>(I::kTh) = quat_log(b.x.q_WB.conjugate() * a.x.q_WB);
  dx.segment<3>(I::kW) = a.x.w_B_rad_s - b.x.w_B_rad_s;
  dx.segment<3>(I::kDf) = a.d.df_W_N - b.d.df_W_N;
  dx.segment<3>(I::kDt) = a.d.dtau_B_Nm - b.d.dtau_B_Nm;
  return dx;
}

Mat18 ekf_error_jacobian(const RigidBodyParams& P, const EkfNominal& n) noexcept {
  const Mat3 R = n.x.q_WB.toRotationMatrix();
  const Vec3& v = n.x.v_B_m_s;
  const Vec3& w = n.x.w_B_rad_s;
  const Mat3 Jinv = P.J_B_kg_m2.inverse();
  const Vec3 g_W(0.0, 0.0, -P.gravity_m_s2);
  const Vec3 a_W = n.d.df_W_N / P.mass_kg + g_W;  // world accel. that R(q)ᵀ maps into v̇_B

  Mat18 A = Mat18::Zero();
  // ṗ_W = R v_B (5): q = q̂ Exp(δθ) ⇒ δṗ = R δv − R[v]× δθ
  A.block<3, 3>(I::kP, I::kV) = R;
  A.block<3, 3>(I::kP, I::kTh) = -R * skew(v);
  // v̇_B = f/m − w×v + Rᵀ(Δf/m + g) (4) ⇒ Rᵀ depends on δθ as (I − [δθ]×)Rᵀ
  A.block<3, 3>(I::kV, I::kV) = -skew(w);
  A.block<3, 3>(I::kV, I::kTh) = skew(R.transpose() * a_W);
  A.block<3, 3>(I::kV, I::kW) = skew(v);
  A.block<3, 3>(I::kV, I::kDf) = R.transpose() / P.mass_kg;
  // δθ̇ = −[w]× δθ + δw (5)
  A.block<3, 3>(I::kTh, I::kTh) = -skew(w);
  A.block<3, 3>(I::kTh, I::kW) = Mat3::Identity();
  // ẇ = J⁻¹(τ + Δτ − w × Jw) (4)
  A.block<3, 3>(I::kW, I::kW) = Jinv * (skew(P.J_B_kg_m2 * w) - skew(w) * P.J_B_kg_m2);
  A.block<3, 3>(I::kW, I::kDt) = Jinv;
  // Δḟ = 0, Δτ̇ = 0 (17): zero rows.
  return A;
}

EkfNominal ekf_process_step(const RigidBodyParams& P, const EkfNominal& n, const Wrench& w,
                            double h, Mat18* F) noexcept {
  const Vec13 x1 = pack(n.x);
  const Vec13 k1 = rigid_body_derivative(P, x1, w, n.d);
  const Vec13 x2 = x1 + 0.5 * h * k1;
  const Vec13 k2 = rigid_body_derivative(P, x2, w, n.d);
  const Vec13 x3 = x1 + 0.5 * h * k2;
  const Vec13 k3 = rigid_body_derivative(P, x3, w, n.d);
  const Vec13 x4 = x1 + h * k3;
  const Vec13 k4 = rigid_body_derivative(P, x4, w, n.d);

  EkfNominal out;
  out.x = RigidBodyState::unpack(x1 + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  out.x.q_WB.normalize();
  out.d = n.d;  // (17)

  if (F != nullptr) {
    // RK4 on the variational equation Φ̇ = A(x(t)) Φ with the same stages.
    const Mat18 Id = Mat18::Identity();
    const Mat18 K1 = ekf_error_jacobian(P, n);
    const Mat18 K2 = ekf_error_jacobian(P, stage(x2, n.d)) * (Id + 0.5 * h * K1);
    const Mat18 K3 = ekf_error_jacobian(P, stage(x3, n.d)) * (Id + 0.5 * h * K2);
    const Mat18 K4 = ekf_error_jacobian(P, stage(x4, n.d)) * (Id + h * K3);
    *F = Id + h / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4);
  }
  return out;
}

DisturbanceEkf::DisturbanceEkf(const RigidBodyParams& model,
                               const DisturbanceEkfParams& p) noexcept
    : model_(model), params_(p) {
  // Response knob → disturbance random-walk PSDs (disturbance_tuning.hpp), per axis in
  // acceleration units, then scaled to force (m²) and torque (J·Jᵀ).
  const double f_meas = p.nominal_measurement_rate_hz;
  const double q_a = p.accel_noise_m_s2_rt_s * p.accel_noise_m_s2_rt_s;
  const double q_al = p.ang_accel_noise_rad_s2_rt_s * p.ang_accel_noise_rad_s2_rt_s;
  const double q_da = disturbance_psd_for_time_constant(
      p.disturbance_time_constant_s, q_a, p.velocity_std_m_s * p.velocity_std_m_s / f_meas);
  const double q_dal = disturbance_psd_for_time_constant(
      p.disturbance_time_constant_s, q_al, p.rate_std_rad_s * p.rate_std_rad_s / f_meas);
  const double m = model.mass_kg;
  const Mat3 J = model.J_B_kg_m2;

  Qc_.block<3, 3>(I::kV, I::kV) = q_a * Mat3::Identity();
  Qc_.block<3, 3>(I::kW, I::kW) = q_al * Mat3::Identity();
  Qc_.block<3, 3>(I::kDf, I::kDf) = m * m * q_da * Mat3::Identity();
  Qc_.block<3, 3>(I::kDt, I::kDt) = q_dal * J * J.transpose();

  R_pose_.block<3, 3>(0, 0) = p.position_std_m * p.position_std_m * Mat3::Identity();
  R_pose_.block<3, 3>(3, 3) = p.attitude_std_rad * p.attitude_std_rad * Mat3::Identity();
  R_twist_.block<3, 3>(0, 0) = p.velocity_std_m_s * p.velocity_std_m_s * Mat3::Identity();
  R_twist_.block<3, 3>(3, 3) = p.rate_std_rad_s * p.rate_std_rad_s * Mat3::Identity();
  gate_ = chi_square_quantile(p.gate_probability, 6.0);
  reset(RigidBodyState{}, Disturbance{});
}

void DisturbanceEkf::reset(const RigidBodyState& x0, const Disturbance& d0) noexcept {
  x_.x = x0;
  x_.x.q_WB.normalize();
  x_.d = d0;
  Vec18 s;
  s << Vec3::Constant(params_.init_position_std_m), Vec3::Constant(params_.init_velocity_std_m_s),
      Vec3::Constant(params_.init_attitude_std_rad), Vec3::Constant(params_.init_rate_std_rad_s),
      Vec3::Constant(params_.init_force_std_N), Vec3::Constant(params_.init_torque_std_Nm);
  prior_var_ = s.cwiseProduct(s);
  P_ = prior_var_.asDiagonal();
  pose_ch_ = Channel{};
  twist_ch_ = Channel{};
  last_wrench_ = hover_wrench(model_, x_.x.q_WB);
  w_act_ = last_wrench_;
  measured_since_predict_ = true;
  nis_pose_ = nis_twist_ = 0.0;
  counters_ = EkfCounters{};
}

bool DisturbanceEkf::resync(const RigidBodyState& x) noexcept {
  if (!(finite3(x.p_W_m) && finite3(x.v_B_m_s) && finite3(x.w_B_rad_s) && x.q_WB.coeffs().allFinite()) ||
      !(x.q_WB.norm() > 0.5)) {
    ++counters_.rejected_nan;
    return false;
  }
  x_.x = x;
  x_.x.q_WB.normalize();
  w_act_ = last_wrench_;  // across the gap the actuators settled on the held command
  const Eigen::Matrix<double, 6, 6> P_dd = P_.bottomRightCorner<6, 6>();
  P_.setZero();
  P_.diagonal().head<12>() = prior_var_.head<12>();
  P_.bottomRightCorner<6, 6>() = P_dd;
  // The samples right after the gap are fused as in a lock-out recovery (ungated until one
  // passes the gate): the commands around a gap change abruptly and the filter, without
  // actuator dynamics, needs a few samples to agree with the vehicle again.
  pose_ch_ = Channel{};
  twist_ch_ = Channel{};
  pose_ch_.recovering = true;
  twist_ch_.recovering = true;
  measured_since_predict_ = true;
  ++counters_.resyncs;
  return true;
}

void DisturbanceEkf::predict(const Wrench& w_cmd_B, double dt_s) noexcept {
  if (!(dt_s > 0.0) || !(dt_s <= kMaxDt_s)) {  // also catches NaN
    ++counters_.rejected_input;
    return;
  }
  if (finite3(w_cmd_B.f_B_N) && finite3(w_cmd_B.tau_B_Nm)) {
    last_wrench_ = w_cmd_B;
  } else {
    ++counters_.rejected_input;  // hold the last good wrench
  }
  const int n = static_cast<int>(std::ceil(dt_s / kMaxSubstep_s - 1e-9));
  const double h = dt_s / n;
  EkfNominal x = x_;
  Mat18 P = P_;
  Wrench w_act = w_act_;
  const double tau_a = params_.actuator_time_constant_s;
  const double decay = tau_a > 0.0 ? std::exp(-h / tau_a) : 0.0;
  const double mean_gain = tau_a > 0.0 ? tau_a / h * (1.0 - decay) : 0.0;
  for (int i = 0; i < n; ++i) {
    // Q_d = ∫₀ʰ e^{As} Q_c e^{Aᵀs} ds to third order in h (exact for the integrator chains
    // p←v, θ←w, v←Δf, w←Δτ): Q_c h + (M + Mᵀ) h²/2 + (A M + (A M)ᵀ + 2 M Aᵀ) h³/6, M = A Q_c.
    const Mat18 A = ekf_error_jacobian(model_, x);
    const Mat18 M = A * Qc_;
    const Mat18 AM = A * M;
    const Mat18 MAt = M * A.transpose();
    const Mat18 Qd = Qc_ * h + (M + M.transpose()) * (0.5 * h * h) +
                     (AM + AM.transpose() + 2.0 * MAt) * (h * h * h / 6.0);
    // Actuator lag (header): the mean of u_a over the sub-step drives eq. (4)-(5).
    Wrench w_mean = last_wrench_;
    if (tau_a > 0.0) {
      const Vec6 u = last_wrench_.stacked(), ua = w_act.stacked();
      w_mean = Wrench::from_stacked(u + (ua - u) * mean_gain);
      w_act = Wrench::from_stacked(u + (ua - u) * decay);
    }
    Mat18 F;
    x = ekf_process_step(model_, x, w_mean, h, &F);
    P = F * P * F.transpose() + Qd;
  }
  P = (0.5 * (P + P.transpose())).eval();  // eval(): no transpose aliasing
  if (!P.allFinite() || !x.x.packed().allFinite() || !x.d.df_W_N.allFinite() ||
      !x.d.dtau_B_Nm.allFinite()) {
    ++counters_.rejected_numeric;  // keep the previous estimate
    return;
  }
  x_ = x;
  P_ = P;
  w_act_ = tau_a > 0.0 ? w_act : last_wrench_;
  ++counters_.predictions;
  if (!measured_since_predict_) ++counters_.predictions_only;
  measured_since_predict_ = false;
}

EkfUpdateResult DisturbanceEkf::update_pose(const Vec3& p_W_m, const Quat& q_WB) noexcept {
  const double qn = q_WB.norm();
  if (!finite3(p_W_m) || !q_WB.coeffs().allFinite() || !(qn > 0.5 && qn < 1.5)) {
    ++counters_.rejected_nan;
    return EkfUpdateResult::kRejectedNaN;
  }
  Vec6 r;
  r << p_W_m - x_.x.p_W_m, quat_log(x_.x.q_WB.conjugate() * q_WB.normalized());
  return update6(r, I::kP, I::kTh, R_pose_, nis_pose_, pose_ch_);
}

EkfUpdateResult DisturbanceEkf::update_twist(const Vec3& v_B_m_s,
                                             const Vec3& w_B_rad_s) noexcept {
  if (!finite3(v_B_m_s) || !finite3(w_B_rad_s)) {
    ++counters_.rejected_nan;
    return EkfUpdateResult::kRejectedNaN;
  }
  Vec6 r;
  r << v_B_m_s - x_.x.v_B_m_s, w_B_rad_s - x_.x.w_B_rad_s;
  return update6(r, I::kV, I::kW, R_twist_, nis_twist_, twist_ch_);
}

EkfUpdateResult DisturbanceEkf::update6(const Vec6& r, int i0, int i1, const Mat6& R,
                                        double& nis, Channel& ch) noexcept {
  // H selects the 3-blocks at i0 and i1: P Hᵀ = [P(:,i0) P(:,i1)], S = H P Hᵀ + R.
  auto innovation = [&](Eigen::Matrix<double, kEkfDim, 6>& PHt, Mat6& S) noexcept {
    PHt.leftCols<3>() = P_.middleCols<3>(i0);
    PHt.rightCols<3>() = P_.middleCols<3>(i1);
    S.topRows<3>() = PHt.middleRows<3>(i0);
    S.bottomRows<3>() = PHt.middleRows<3>(i1);
    S += R;
  };
  Eigen::Matrix<double, kEkfDim, 6> PHt;
  Mat6 S;
  innovation(PHt, S);
  Eigen::LLT<Mat6> llt(S);
  if (llt.info() != Eigen::Success) {
    ++counters_.rejected_numeric;
    nis = std::nan("");
    return EkfUpdateResult::kRejectedNumeric;
  }
  nis = r.dot(llt.solve(r));
  bool ungated = false;
  if (!(nis <= gate_)) {  // also a NaN NIS
    if (!ch.recovering && ch.consecutive_rejections + 1 >= params_.gate_recovery_samples) {
      // Lock-out: re-inflate this channel's states and the disturbances by the prior (adding
      // a PSD diagonal keeps P PD) and fuse ungated until a sample passes the gate again.
      ch.recovering = true;
      ++counters_.gate_recoveries;
      for (int b : {i0, i1, static_cast<int>(I::kDf), static_cast<int>(I::kDt)})
        for (int j = b; j < b + 3; ++j) P_(j, j) += prior_var_(j);
      innovation(PHt, S);
      llt.compute(S);
      if (llt.info() != Eigen::Success) {
        ++counters_.rejected_numeric;
        return EkfUpdateResult::kRejectedNumeric;
      }
    }
    if (!ch.recovering) {
      ++ch.consecutive_rejections;
      ++counters_.rejected_gate;
      return EkfUpdateResult::kRejectedGate;
    }
    ungated = true;
  } else {
    ch.recovering = false;
  }
  ch.consecutive_rejections = 0;
  // K = P Hᵀ S⁻¹ (S symmetric ⇒ Kᵀ = S⁻¹ H P).
  const Eigen::Matrix<double, kEkfDim, 6> K = llt.solve(PHt.transpose()).transpose();
  const Vec18 dx = K * r;

  // Joseph form: P⁺ = (I − KH) P (I − KH)ᵀ + K R Kᵀ — symmetric PSD by construction.
  Mat18 IKH = Mat18::Identity();
  IKH.middleCols<3>(i0) -= K.leftCols<3>();
  IKH.middleCols<3>(i1) -= K.rightCols<3>();
  Mat18 P = IKH * P_ * IKH.transpose() + K * R * K.transpose();

  // Inject into the nominal and reset the attitude error: δθ⁺ ≈ (I − ½[δθ]×) δθ.
  const EkfNominal x = ekf_boxplus(x_, dx);
  Mat18 G = Mat18::Identity();
  G.block<3, 3>(I::kTh, I::kTh) -= 0.5 * skew(dx.segment<3>(I::kTh));
  P = G * P * G.transpose();
  P = (0.5 * (P + P.transpose())).eval();  // eval(): no transpose aliasing
  if (!P.allFinite() || !dx.allFinite()) {
    ++counters_.rejected_numeric;
    return EkfUpdateResult::kRejectedNumeric;
  }
  x_ = x;
  P_ = P;
  ++counters_.accepted;
  if (ungated) ++counters_.accepted_recovery;
  measured_since_predict_ = true;
  return ungated ? EkfUpdateResult::kAcceptedRecovery : EkfUpdateResult::kAccepted;
}

}  // namespace omav
