#include "core/estimation/disturbance_ekf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/estimation/chi_square.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 << 0.10, 0.004, -0.002, 0.004, 0.11, 0.003, -0.002, 0.003, 0.18;
  return P;
}

// A generic operating point: moving, rotating, tilted, with disturbances.
EkfNominal operating_point() {
  EkfNominal n;
  n.x.p_W_m = Vec3(0.3, -1.2, 2.0);
  n.x.v_B_m_s = Vec3(1.1, -0.4, 0.7);
  n.x.q_WB = quat_from_euler_zyx(0.8, -0.35, 0.5);
  n.x.w_B_rad_s = Vec3(0.9, -1.4, 2.1);
  n.d.df_W_N = Vec3(1.0, -0.5, -2.0);
  n.d.dtau_B_Nm = Vec3(0.05, -0.1, 0.5);
  return n;
}

Wrench some_wrench(const RigidBodyParams& P) {
  Wrench w = hover_wrench(P, quat_from_euler_zyx(0.8, -0.35, 0.5));
  w.f_B_N += Vec3(2.0, -1.0, 3.0);
  w.tau_B_Nm = Vec3(0.2, -0.3, 0.1);
  return w;
}

// Central finite differences of the discrete process model in error coordinates.
Mat18 finite_difference_F(const RigidBodyParams& P, const EkfNominal& x, const Wrench& w,
                          double h, double eps) {
  const EkfNominal y0 = ekf_process_step(P, x, w, h, nullptr);
  Mat18 F;
  for (int j = 0; j < kEkfDim; ++j) {
    Vec18 e = Vec18::Zero();
    e(j) = eps;
    const Vec18 dp = ekf_boxminus(ekf_process_step(P, ekf_boxplus(x, e), w, h, nullptr), y0);
    const Vec18 dm = ekf_boxminus(ekf_process_step(P, ekf_boxplus(x, -e), w, h, nullptr), y0);
    F.col(j) = (dp - dm) / (2.0 * eps);
  }
  return F;
}

TEST(DisturbanceEkf, TransitionMatrixMatchesFiniteDifferencesOfTheDiscreteModel) {
  const RigidBodyParams P = model();
  const EkfNominal x = operating_point();
  const Wrench w = some_wrench(P);
  for (double h : {0.005, 0.01}) {
    Mat18 F;
    ekf_process_step(P, x, w, h, &F);
    const Mat18 Ffd = finite_difference_F(P, x, w, h, 1e-6);
    const Mat18 D = F - Ffd;
    // Off-identity content of F is O(h) (~5e-2); a first-order F = I + A h is already off by
    // ~5e-4 at h = 5 ms, a wrong block by far more. Measured: 2e-10 (5 ms), 6e-10 (10 ms).
    EXPECT_LT(D.cwiseAbs().maxCoeff(), 1e-8) << "h = " << h << "\nF - Ffd =\n" << D;
    EXPECT_GT((F - Mat18::Identity()).cwiseAbs().maxCoeff(), 1e-2);
  }
}

TEST(DisturbanceEkf, ContinuousJacobianMatchesFiniteDifferencesOfTheModel) {
  // A = ∂δẋ/∂δx: (x ⊞ εe_j stepped by a tiny h) gives δẋ ≈ (F − I)/h → A as h → 0.
  const RigidBodyParams P = model();
  const EkfNominal x = operating_point();
  const Wrench w = some_wrench(P);
  const double h = 1e-5;
  const Mat18 A = ekf_error_jacobian(P, x);
  const Mat18 Afd = (finite_difference_F(P, x, w, h, 1e-6) - Mat18::Identity()) / h;
  EXPECT_LT((A - Afd).cwiseAbs().maxCoeff(), 2e-3 * (1.0 + A.cwiseAbs().maxCoeff()))
      << (A - Afd);
}

TEST(DisturbanceEkf, PoseUpdateOnDiagonalPriorGivesScalarKalmanPosterior) {
  const RigidBodyParams P = model();
  DisturbanceEkfParams p;
  DisturbanceEkf ekf(P, p);
  ekf.reset(RigidBodyState{});
  const double s0 = p.init_position_std_m * p.init_position_std_m;
  const double r = p.position_std_m * p.position_std_m;
  const Vec3 z(0.004, -0.003, 0.002);  // well inside the gate
  ASSERT_EQ(ekf.update_pose(z, Quat::Identity()), EkfUpdateResult::kAccepted);
  // Independent axes: p⁺ = s0/(s0+r) z, P⁺ = s0 r/(s0+r).
  EXPECT_NEAR((ekf.state().p_W_m - s0 / (s0 + r) * z).norm(), 0.0, 1e-15);
  EXPECT_NEAR(ekf.covariance()(0, 0), s0 * r / (s0 + r), 1e-18);
  EXPECT_NEAR(ekf.covariance()(2, 2), s0 * r / (s0 + r), 1e-18);
  // NIS = Σ z²/(s0+r).
  EXPECT_NEAR(ekf.last_nis_pose(), z.squaredNorm() / (s0 + r), 1e-9);
}

TEST(DisturbanceEkf, GateIsTheChiSquareQuantileOfSixDof) {
  DisturbanceEkfParams p;
  p.gate_probability = 0.999;
  const DisturbanceEkf ekf(model(), p);
  EXPECT_NEAR(ekf.gate_threshold(), 22.458, 1e-3);
}

TEST(DisturbanceEkf, KnobSetsDisturbanceNoiseFromVelocityNoiseAndTimeConstant) {
  DisturbanceEkfParams p;
  p.disturbance_time_constant_s = 0.5;
  p.accel_noise_m_s2_rt_s = 0.0;  // no white model noise: ω_n² = 2/τ², q_Δa = 4 r / τ⁴
  p.ang_accel_noise_rad_s2_rt_s = 0.0;
  p.velocity_std_m_s = 0.02;
  p.rate_std_rad_s = 0.01;
  p.nominal_measurement_rate_hz = 100.0;
  const RigidBodyParams P = model();
  const DisturbanceEkf ekf(P, p);
  // r_v = 4e-4/100 = 4e-6: q_Δa = 4·4e-6/0.0625 = 2.56e-4; Q_Δf = m² q_Δa.
  EXPECT_NEAR(ekf.process_noise_psd()(EkfIdx::kDf, EkfIdx::kDf), 4.5 * 4.5 * 2.56e-4, 1e-15);
  // r_ω = 1e-6: q_Δα = 6.4e-5; Q_Δτ = q_Δα J Jᵀ.
  const Mat3 Qt = ekf.process_noise_psd().block<3, 3>(EkfIdx::kDt, EkfIdx::kDt);
  EXPECT_NEAR((Qt - 6.4e-5 * P.J_B_kg_m2 * P.J_B_kg_m2).norm(), 0.0, 1e-18);
}

TEST(DisturbanceEkf, CovarianceStaysSymmetricPositiveDefinite) {
  const RigidBodyParams P = model();
  DisturbanceEkf ekf(P, DisturbanceEkfParams{});
  ekf.reset(operating_point().x);
  const Wrench w = some_wrench(P);
  for (int k = 0; k < 2000; ++k) {
    ekf.predict(w, 0.005);
    if (k % 2 == 0) {
      // Feed the filter its own prediction: innovations are zero, the gate passes.
      ekf.update_pose(ekf.state().p_W_m, ekf.state().q_WB);
      ekf.update_twist(ekf.state().v_B_m_s, ekf.state().w_B_rad_s);
    }
  }
  const Mat18& C = ekf.covariance();
  EXPECT_EQ((C - C.transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Mat18> es(C);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(ekf.counters().accepted, 2000u);
  EXPECT_EQ(ekf.counters().predictions, 2000u);
  // Samples follow even predictions: each of the 999 even ones after the first follows a
  // sample-less interval.
  EXPECT_EQ(ekf.counters().predictions_only, 999u);
}

TEST(DisturbanceEkf, PredictAndUpdateDoNotAllocate) {
  const RigidBodyParams P = model();
  DisturbanceEkf ekf(P, DisturbanceEkfParams{});
  ekf.reset(RigidBodyState{});
  const Wrench w = hover_wrench(P, Quat::Identity());
  test::HeapGuard g;
  for (int k = 0; k < 100; ++k) {
    ekf.predict(w, 0.005);
    ekf.predict(w, 0.035);  // sub-stepped
    ekf.update_pose(Vec3(0.001, 0.0, 0.0), Quat::Identity());
    ekf.update_twist(Vec3::Zero(), Vec3::Zero());
    ekf.update_pose(Vec3(10.0, 0.0, 0.0), Quat::Identity());  // gated
    ekf.update_twist(Vec3::Constant(std::nan("")), Vec3::Zero());
  }
  for (int k = 0; k < 10; ++k) ekf.update_twist(Vec3(5.0, 0.0, 0.0), Vec3::Zero());  // lock-out
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(ekf.counters().gate_recoveries, 1u);  // the recovery path ran inside the guard
}

TEST(DisturbanceEkf, BadInputsAreRefusedAndCounted) {
  const RigidBodyParams P = model();
  DisturbanceEkf ekf(P, DisturbanceEkfParams{});
  ekf.reset(RigidBodyState{});
  const EkfNominal before = ekf.nominal();
  ekf.predict(hover_wrench(P, Quat::Identity()), -0.01);
  ekf.predict(hover_wrench(P, Quat::Identity()), std::nan(""));
  ekf.predict(hover_wrench(P, Quat::Identity()), 2.0);
  EXPECT_EQ(ekf.counters().rejected_input, 3u);
  EXPECT_EQ(ekf.counters().predictions, 0u);
  EXPECT_EQ(ekf_boxminus(ekf.nominal(), before).norm(), 0.0);
  // A NaN wrench: the last good one (hover) is held, so the state stays at rest.
  Wrench bad;
  bad.f_B_N.x() = std::nan("");
  ekf.predict(bad, 0.005);
  EXPECT_EQ(ekf.counters().rejected_input, 4u);
  EXPECT_LT(ekf.state().v_B_m_s.norm(), 1e-12);
  // NaN / degenerate pose and twist.
  EXPECT_EQ(ekf.update_pose(Vec3(std::nan(""), 0, 0), Quat::Identity()),
            EkfUpdateResult::kRejectedNaN);
  EXPECT_EQ(ekf.update_pose(Vec3::Zero(), Quat(0, 0, 0, 0)), EkfUpdateResult::kRejectedNaN);
  EXPECT_EQ(ekf.update_twist(Vec3::Zero(), Vec3(0, INFINITY, 0)), EkfUpdateResult::kRejectedNaN);
  EXPECT_EQ(ekf.counters().rejected_nan, 3u);
  EXPECT_TRUE(ekf.covariance().allFinite());
}

// resync() after a gap: the kinematic state is the sample's, its covariance the prior with no
// correlation to the disturbances, the disturbance estimate and its covariance are kept, and a
// sample that would fail the gate right after is fused (recovery), once.
TEST(DisturbanceEkf, ResyncTakesTheSampleKeepsTheDisturbanceAndFusesTheNextSamplesUngated) {
  const RigidBodyParams P = model();
  DisturbanceEkfParams p;
  DisturbanceEkf ekf(P, p);
  const EkfNominal op = operating_point();
  ekf.reset(op.x, op.d);
  const Wrench w = some_wrench(P);
  for (int k = 0; k < 20; ++k) {  // correlate the kinematics with the disturbances
    ekf.predict(w, 0.005);
    ekf.update_pose(ekf.state().p_W_m, ekf.state().q_WB);
    ekf.update_twist(ekf.state().v_B_m_s, ekf.state().w_B_rad_s);
  }
  using I = EkfIdx;
  const auto cross = [](const Mat18& M) { return M.block<12, 6>(0, I::kDf).norm() + M.block<6, 12>(I::kDf, 0).norm(); };
  ASSERT_GT(cross(ekf.covariance()), 0.0);
  const Disturbance d_before = ekf.disturbance();
  const Eigen::Matrix<double, 6, 6> Pdd_before = ekf.covariance().bottomRightCorner<6, 6>();

  RigidBodyState z = op.x;
  z.p_W_m += Vec3(0.5, 0.0, 0.0);
  z.w_B_rad_s += Vec3(0.0, 0.0, 1.0);
  ASSERT_TRUE(ekf.resync(z));
  EXPECT_EQ(ekf.counters().resyncs, 1u);
  EXPECT_EQ(ekf.state().p_W_m, z.p_W_m);
  EXPECT_EQ(ekf.state().w_B_rad_s, z.w_B_rad_s);
  EXPECT_EQ(ekf.disturbance().df_W_N, d_before.df_W_N);
  EXPECT_EQ(ekf.disturbance().dtau_B_Nm, d_before.dtau_B_Nm);
  const Mat18& C = ekf.covariance();
  EXPECT_EQ(cross(C), 0.0);
  EXPECT_EQ((C.bottomRightCorner<6, 6>() - Pdd_before).norm(), 0.0);
  EXPECT_NEAR(C(I::kP, I::kP), p.init_position_std_m * p.init_position_std_m, 1e-15);
  EXPECT_NEAR(C(I::kW, I::kW), p.init_rate_std_rad_s * p.init_rate_std_rad_s, 1e-15);

  // 20 cm off right after the resync: beyond the gate, yet fused (recovery) once.
  ekf.predict(w, 0.005);
  const EkfUpdateResult r = ekf.update_pose(ekf.state().p_W_m + Vec3(0.0, 0.2, 0.0), ekf.state().q_WB);
  EXPECT_EQ(r, EkfUpdateResult::kAcceptedRecovery);
  EXPECT_GT(ekf.last_nis_pose(), ekf.gate_threshold());
  // A non-finite sample is refused and changes nothing.
  const EkfNominal before = ekf.nominal();
  RigidBodyState bad = z;
  bad.v_B_m_s.x() = std::nan("");
  EXPECT_FALSE(ekf.resync(bad));
  // Compared field by field (boxminus of equal states is ~1e-17, not 0, with FMA on aarch64).
  EXPECT_EQ(ekf.state().p_W_m, before.x.p_W_m);
  EXPECT_EQ(ekf.state().v_B_m_s, before.x.v_B_m_s);
  EXPECT_EQ(ekf.state().q_WB.coeffs(), before.x.q_WB.coeffs());
  EXPECT_EQ(ekf.state().w_B_rad_s, before.x.w_B_rad_s);
  EXPECT_EQ(ekf.disturbance().df_W_N, before.d.df_W_N);
  EXPECT_EQ(ekf.disturbance().dtau_B_Nm, before.d.dtau_B_Nm);
}

}  // namespace
}  // namespace omav
