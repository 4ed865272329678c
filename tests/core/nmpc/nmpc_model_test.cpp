#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>

#include "core/nmpc/care.hpp"
#include "core/nmpc/nmpc_cost.hpp"
#include "core/nmpc/nmpc_model.hpp"
#include "core/nmpc/rk4_sensitivity.hpp"
#include "core/nmpc/terminal_weight.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::nmpc {
namespace {

RigidBodyParams body() {
  RigidBodyParams rb;
  rb.mass_kg = 4.5;
  rb.J_B_kg_m2 << 0.10, 0.01, -0.005, 0.01, 0.11, 0.002, -0.005, 0.002, 0.18;
  return rb;
}

ModelParams model_with_disturbance() {
  ModelParams m = ModelParams::from(body());
  m.df_W_N = Vec3(1.0, -0.5, -2.0);
  m.dtau_B_Nm = Vec3(0.05, -0.02, 0.5);
  return m;
}

// An agile state: tilted, moving, rotating at up to ~2 rad/s, with a non-hover wrench.
VecX agile_state(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  RigidBodyState s;
  s.p_W_m = Vec3(U(gen), U(gen), 1.0 + U(gen));
  s.v_B_m_s = 2.0 * Vec3(U(gen), U(gen), U(gen));
  s.q_WB = quat_from_euler_zyx(3.0 * U(gen), 1.0 * U(gen), 1.0 * U(gen));
  s.w_B_rad_s = 2.0 * Vec3(U(gen), U(gen), U(gen));
  Wrench w;
  w.f_B_N = Vec3(5.0 * U(gen), 5.0 * U(gen), 44.0 + 5.0 * U(gen));
  w.tau_B_Nm = Vec3(U(gen), U(gen), U(gen));
  return pack_state(w, s);
}

VecU agile_input(unsigned seed) {
  std::mt19937 gen(seed + 1000);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  VecU u;
  u << 40.0 * U(gen), 40.0 * U(gen), 40.0 * U(gen), 5.0 * U(gen), 5.0 * U(gen), 5.0 * U(gen);
  return u;
}

TEST(NmpcModel, RigidBodyPartEqualsTheProjectModelOfEq4And5) {
  const ModelParams m = model_with_disturbance();
  const RigidBodyParams rb = body();
  for (unsigned seed = 1; seed < 20; ++seed) {
    const VecX x = agile_state(seed);
    const VecX xd = model_derivative(m, x, agile_input(seed));
    const Vec13 ref = rigid_body_derivative(rb, x.segment<13>(kP),
                                            Wrench{x.segment<3>(kF), x.segment<3>(kTau)},
                                            Disturbance{m.df_W_N, m.dtau_B_Nm});
    EXPECT_LE((xd.segment<13>(kP) - ref).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_EQ(xd.head<6>(), agile_input(seed));  // ḟ = u_f, τ̇ = u_τ (eq. 10)
  }
}

TEST(NmpcModel, RotationUsesTheNormalisedQuaternion) {
  const ModelParams m = model_with_disturbance();
  VecX x = agile_state(3);
  const VecX xd = model_derivative(m, x, VecU::Zero());
  x.segment<4>(kQ) *= 1.01;  // |q| ≠ 1 must not scale R(q)
  const VecX xd2 = model_derivative(m, x, VecU::Zero());
  EXPECT_LE((xd.segment<6>(kP) - xd2.segment<6>(kP)).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(NmpcModel, IntegratorJacobiansMatchCentralFiniteDifferences) {
  const ModelParams m = model_with_disturbance();
  Rk4Workspace ws;
  for (unsigned seed = 1; seed < 6; ++seed) {
    const VecX x = agile_state(seed);
    const VecU u = agile_input(seed);
    VecX xn;
    MatXX A;
    MatXU B;
    rk4_integrate_sens(m, x, u, 0.05, 2, xn, A, B, ws);
    EXPECT_LE((xn - rk4_integrate(m, x, u, 0.05, 2)).lpNorm<Eigen::Infinity>(), 1e-14);
    const double h = 1e-6;
    for (int j = 0; j < kNx; ++j) {
      VecX xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      const VecX fd = (rk4_integrate(m, xp, u, 0.05, 2) - rk4_integrate(m, xm, u, 0.05, 2)) / (2 * h);
      EXPECT_LE((A.col(j) - fd).lpNorm<Eigen::Infinity>(), 1e-7) << "x col " << j;
    }
    for (int j = 0; j < kNu; ++j) {
      VecU up = u, um = u;
      up(j) += h;
      um(j) -= h;
      const VecX fd = (rk4_integrate(m, x, up, 0.05, 2) - rk4_integrate(m, x, um, 0.05, 2)) / (2 * h);
      EXPECT_LE((B.col(j) - fd).lpNorm<Eigen::Infinity>(), 1e-7) << "u col " << j;
    }
  }
}

struct PredictionError {
  double p_m, v_m_s, q_rad, w_rad_s, qnorm;
};

// 20 intervals of 50 ms with `substeps` RK4 steps each, against 10 000 steps of 0.1 ms of
// the project's rigid-body RK4 with the wrench ramp f(t) = f_k + u_k (t − t_k) sampled at each
// fine step's midpoint. The state is agile for this vehicle: 2 m/s, 1.5 rad/s, tilted, with
// wrench rates up to 8 N/s and 1 Nm/s, torque 0.2 Nm, under disturbance.
PredictionError prediction_error(int substeps) {
  const ModelParams m = model_with_disturbance();
  const RigidBodyParams rb = body();
  const Disturbance d{m.df_W_N, m.dtau_B_Nm};
  VecX x = agile_state(11);
  x.segment<3>(kW) = Vec3(1.0, -0.8, 0.5);
  x.segment<3>(kTau) = Vec3(0.2, -0.1, 0.1);
  RigidBodyState s = RigidBodyState::unpack(x.segment<13>(kP));
  Vec6 w = x.head<6>();
  for (int k = 0; k < 20; ++k) {
    const VecU u = 0.2 * agile_input(static_cast<unsigned>(k));
    x = rk4_integrate(m, x, u, 0.05, substeps);
    for (int i = 0; i < 500; ++i) {
      const Vec6 wm = w + u * 0.5e-4;
      s = rigid_body_rk4(rb, s, Wrench::from_stacked(wm), d, 1e-4);
      w += u * 1e-4;
    }
  }
  EXPECT_LE((x.head<6>() - w).lpNorm<Eigen::Infinity>(), 1e-9);  // wrench states exact
  const Quat q = from_wxyz(x.segment<4>(kQ)).normalized();
  return {(x.segment<3>(kP) - s.p_W_m).norm(), (x.segment<3>(kV) - s.v_B_m_s).norm(),
          quat_log(q * s.q_WB.conjugate()).norm(), (x.segment<3>(kW) - s.w_B_rad_s).norm(),
          std::abs(x.segment<4>(kQ).norm() - 1.0)};
}

TEST(NmpcModel, PredictionOverOneSecondMatchesFineStepReference) {
  const PredictionError e2 = prediction_error(2);  // the configured default
  EXPECT_LE(e2.p_m, 1e-4);       // 0.1 mm after 1 s
  EXPECT_LE(e2.v_m_s, 5e-4);
  EXPECT_LE(e2.q_rad, 1e-4);
  EXPECT_LE(e2.w_rad_s, 1e-4);
  EXPECT_LE(e2.qnorm, 1e-5);     // not renormalised inside the map; the solver renormalises
  // Fourth order: halving the step divides the error by ~16 (so it is integration error,
  // not a model mismatch).
  const PredictionError e4 = prediction_error(4);
  EXPECT_LE(e4.v_m_s, e2.v_m_s / 8.0);
  EXPECT_LE(e4.p_m, e2.p_m / 8.0);
  std::printf("prediction error after 1 s, 2 sub-steps: p %.2e m, v %.2e m/s, q %.2e rad, "
              "w %.2e rad/s; 4 sub-steps: p %.2e m, v %.2e m/s\n",
              e2.p_m, e2.v_m_s, e2.q_rad, e2.w_rad_s, e4.p_m, e4.v_m_s);
}

TEST(NmpcModel, IntegratorDoesNotTouchTheHeap) {
  const ModelParams m = model_with_disturbance();
  Rk4Workspace ws;
  VecX xn;
  MatXX A;
  MatXU B;
  const VecX x = agile_state(2);
  omav::test::HeapGuard g;
  rk4_integrate_sens(m, x, agile_input(2), 0.05, 2, xn, A, B, ws);
  EXPECT_EQ(g.count(), 0u);
}

TEST(NmpcCost, ResidualJacobianMatchesFiniteDifferencesAndEq13) {
  NodeReference r;
  r.p_W = Vec3(0.3, -0.2, 1.0);
  r.v_W = Vec3(0.5, 0.1, -0.2);
  r.q = to_wxyz(quat_from_euler_zyx(0.4, -0.2, 0.3));
  r.w_B = Vec3(0.2, -0.1, 0.3);
  r.wrench << 1.0, 2.0, 44.0, 0.1, -0.1, 0.0;
  const VecX x = agile_state(5);
  VecH h;
  MatHX J;
  stage_residual(x, r, h, J);
  EXPECT_LE((h.segment<3>(12) - quat_error(from_wxyz(x.segment<4>(kQ)), from_wxyz(r.q))).norm(),
            1e-14);  // eq. 13 as core/math implements it
  const Vec3 vW = from_wxyz(x.segment<4>(kQ)) * Vec3(x.segment<3>(kV));
  EXPECT_LE((h.segment<3>(9) - (vW - r.v_W)).norm(), 1e-12);  // world-frame velocity error
  for (int j = 0; j < kNx; ++j) {
    VecX xp = x, xm = x;
    xp(j) += 1e-6;
    xm(j) -= 1e-6;
    VecH hp, hm;
    MatHX Jd;
    stage_residual(xp, r, hp, Jd);
    stage_residual(xm, r, hm, Jd);
    EXPECT_LE((J.col(j) - (hp - hm) / 2e-6).lpNorm<Eigen::Infinity>(), 1e-8) << j;
  }
}

TEST(NmpcCost, WrenchFeedforwardMakesTheModelFollowTheReference) {
  // With f_ref, τ_ref applied, the model's v̇_W and ω̇_B equal the reference's a and ω̇.
  const ModelParams m = model_with_disturbance();
  ReferencePoint r;
  r.q_WB = quat_from_euler_zyx(0.3, 0.2, -0.1);
  r.v_W_m_s = Vec3(0.4, -0.3, 0.1);
  r.a_W_m_s2 = Vec3(0.8, -0.5, 0.3);
  r.w_B_rad_s = Vec3(0.3, -0.6, 0.9);
  r.wdot_B_rad_s2 = Vec3(-1.0, 0.5, 0.7);
  const Vec6 ff = wrench_feedforward(m, r);
  RigidBodyState s;
  s.q_WB = r.q_WB;
  s.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
  s.w_B_rad_s = r.w_B_rad_s;
  const VecX x = pack_state(Wrench::from_stacked(ff), s);
  const VecX xd = model_derivative(m, x, VecU::Zero());
  const Mat3 Rm = r.q_WB.toRotationMatrix();
  const Vec3 a_W = Rm * (xd.segment<3>(kV) + s.w_B_rad_s.cross(s.v_B_m_s));  // d(R v)/dt
  EXPECT_LE((a_W - r.a_W_m_s2).norm(), 1e-12);
  EXPECT_LE((xd.segment<3>(kW) - r.wdot_B_rad_s2).norm(), 1e-12);
}

TEST(Care, DoubleIntegratorMatchesClosedForm) {
  // ẍ = u, Q = diag(q1, q2), R = r:  P12 = √(q1 r), P22 = √(r(q2 + 2 P12)), P11 = P12 P22 / r.
  const double q1 = 3.0, q2 = 0.5, r = 0.2;
  Eigen::MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << q1, 0, 0, q2;
  R << r;
  const CareResult c = solve_care(A, B, Q, R);
  ASSERT_TRUE(c.ok);
  const double p12 = std::sqrt(q1 * r), p22 = std::sqrt(r * (q2 + 2 * p12)), p11 = p12 * p22 / r;
  EXPECT_NEAR(c.P(0, 0), p11, 1e-10);
  EXPECT_NEAR(c.P(0, 1), p12, 1e-10);
  EXPECT_NEAR(c.P(1, 0), p12, 1e-10);
  EXPECT_NEAR(c.P(1, 1), p22, 1e-10);
}

TEST(TerminalWeight, CareSolutionAtHoverSolvesItsEquationTo1e8Relative) {
  NmpcParams p;
  const RigidBodyParams rb = body();
  const TerminalWeight t = terminal_weight(rb, p);
  ASSERT_TRUE(t.ok);
  MatH A;
  MatHU B;
  hover_error_dynamics(rb, A, B);
  const Eigen::MatrixXd Q = stage_weight_diag(p).asDiagonal();
  const Eigen::MatrixXd R = input_weight_diag(p).asDiagonal();
  const Eigen::MatrixXd P = t.P_care;
  const double rel = care_residual(A, B, Q, R, P).norm() / Q.norm();
  EXPECT_LE(rel, 1e-8);
  EXPECT_LE((P - P.transpose()).norm(), 1e-9 * P.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);
  // Stabilising: A − B R⁻¹ Bᵀ P is Hurwitz.
  const Eigen::MatrixXd Acl = A - B * R.inverse() * B.transpose() * P;
  EXPECT_LT(Eigen::EigenSolver<Eigen::MatrixXd>(Acl).eigenvalues().real().maxCoeff(), 0.0);
  EXPECT_LE((t.Q_N - t.P_care / p.dt_s).norm(), 1e-12 * t.Q_N.norm());
}

TEST(TerminalWeight, HoverErrorDynamicsMatchFiniteDifferencesOfTheModelInErrorCoordinates) {
  // e = h(x) at a hover reference; x(e) inverts h; ė = ∂h/∂x · f(x(e), u).
  const RigidBodyParams rb = body();
  const ModelParams m = ModelParams::from(rb);
  NodeReference r;
  r.wrench.head<3>() = Vec3(0.0, 0.0, rb.mass_kg * rb.gravity_m_s2);
  auto x_of = [&](const VecH& e) {
    VecX x;
    x.head<6>() = r.wrench + e.head<6>();
    x.segment<3>(kP) = e.segment<3>(6);
    const Vec3 eq = e.segment<3>(12);
    const Vec4 q(std::sqrt(1.0 - eq.squaredNorm()), eq.x(), eq.y(), eq.z());
    x.segment<4>(kQ) = q;
    x.segment<3>(kV) = from_wxyz(q).conjugate() * Vec3(e.segment<3>(9));
    x.segment<3>(kW) = e.segment<3>(15);
    return x;
  };
  auto edot = [&](const VecH& e, const VecU& u) {
    const VecX x = x_of(e);
    VecH h;
    MatHX J;
    stage_residual(x, r, h, J);
    return VecH(J * model_derivative(m, x, u));
  };
  MatH A;
  MatHU B;
  hover_error_dynamics(rb, A, B);
  for (int j = 0; j < kNh; ++j) {
    VecH ep = VecH::Zero(), em = VecH::Zero();
    ep(j) = 1e-6;
    em(j) = -1e-6;
    EXPECT_LE((A.col(j) - (edot(ep, VecU::Zero()) - edot(em, VecU::Zero())) / 2e-6)
                  .lpNorm<Eigen::Infinity>(), 1e-6) << j;
  }
  for (int j = 0; j < kNu; ++j) {
    VecU up = VecU::Zero(), um = VecU::Zero();
    up(j) = 1e-6;
    um(j) = -1e-6;
    EXPECT_LE((B.col(j) - (edot(VecH::Zero(), up) - edot(VecH::Zero(), um)) / 2e-6)
                  .lpNorm<Eigen::Infinity>(), 1e-6) << j;
  }
}

}  // namespace
}  // namespace omav::nmpc
