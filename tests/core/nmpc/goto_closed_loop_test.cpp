// The go-to of core/reference/goto_reference.hpp flown by the NMPC on the rigid-body plant
// (eq. 4-5, 1 kHz RK4, no actuator dynamics, no disturbance, exact state): the case
// of a pose 2 m and 90° of yaw away from hover. Measures the settling time and checks that
// every wrench the NMPC applies stays inside its bounds.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/nmpc/nmpc_controller.hpp"
#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/goto_reference.hpp"

namespace omav::nmpc {
namespace {

constexpr double kPi = 3.14159265358979323846;

// config/omav.yaml: vehicle (mass, inertia, wrench_limits) and nmpc weights and bounds.
NmpcParams omav_nmpc() {
  NmpcParams p;
  p.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  p.f_min_B_N = -p.f_max_B_N;
  p.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  p.fdot_max_B_N_s = Vec3::Constant(200.0);
  p.taudot_max_B_Nm_s = Vec3::Constant(40.0);
  p.q_position = Vec3(2000.0, 2000.0, 30000.0);
  p.q_velocity = Vec3(50.0, 50.0, 200.0);
  p.q_attitude = Vec3::Constant(5000.0);
  p.q_rate = Vec3::Constant(50.0);
  return p;
}

TEST(GotoClosedLoop, TwoMetresAndNinetyDegreesSettleInsideTheBounds) {
  RigidBodyParams rb;
  rb.mass_kg = 4.5;
  rb.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  const NmpcParams np = omav_nmpc();
  auto c = NmpcController::create(np, rb);
  ASSERT_TRUE(c);

  const Vec3 p0(0.0, 0.0, 1.0), pT(2.0, 0.0, 1.0);
  const Quat qT = quat_from_euler_zyx(kPi / 2.0, 0.0, 0.0);
  const double t_cmd = 1.0;  // hover, then the go-to command
  ReferencePoint hover;
  hover.p_W_m = p0;
  GotoReference g;
  g.set(hover, 0.0, p0, Quat::Identity(), 0.5);  // hold p0 until the command
  RigidBodyState s;
  s.p_W_m = p0;
  Wrench w_applied = hover_wrench(rb, s.q_WB), w_prev = w_applied;
  WrenchTrajectory traj;
  double settled_at = -1.0, max_fdot = 0.0, max_taudot = 0.0;
  Vec3 max_f = Vec3::Zero(), max_tau = Vec3::Zero();
  ReferencePlan plan;
  for (int i = 0; i < 600; ++i) {
    const double t = 0.01 * i;
    if (i == static_cast<int>(t_cmd / 0.01)) {
      plan = g.plan(g.evaluate(t), t, pT, qT, rb, reference_bounds(np), ReferencePlanParams{});
      ASSERT_TRUE(plan.ok());
    }
    ControllerInput in;
    in.t_s = t;
    in.x = s;
    in.w_applied = w_applied;
    in.ref = &g;
    ASSERT_EQ(c->compute(in, traj), ControllerStatus::kOk) << t;
    c->prepare(t + 0.01);
    for (int j = 0; j < 10; ++j) {
      const double tj = t + 0.001 * j;
      s = rigid_body_rk4(rb, s, traj.at(tj + 0.0005), {}, 0.001);
      w_applied = traj.at(tj + 0.001);
      max_f = max_f.cwiseMax(w_applied.f_B_N.cwiseAbs());
      max_tau = max_tau.cwiseMax(w_applied.tau_B_Nm.cwiseAbs());
      const Vec6 rate = (w_applied.stacked() - w_prev.stacked()) / 0.001;
      w_prev = w_applied;
      max_fdot = std::max(max_fdot, rate.head<3>().lpNorm<Eigen::Infinity>());
      max_taudot = std::max(max_taudot, rate.tail<3>().lpNorm<Eigen::Infinity>());
    }
    // Settled: within 1 cm and 1° of the target, and staying there.
    const double t_end = t + 0.01;
    const bool inside = (s.p_W_m - pT).norm() < 0.01 && s.q_WB.angularDistance(qT) < kPi / 180.0;
    if (t_end > t_cmd && inside && settled_at < 0.0) settled_at = t_end;
    if (!inside) settled_at = -1.0;
  }
  std::printf("2 m / 90 deg go-to: reference duration %.3f s; NMPC on the rigid body settles "
              "(1 cm, 1 deg) %.3f s after the command; max |f| [%.1f %.1f %.1f] N, |tau| "
              "[%.2f %.2f %.2f] Nm, |fdot| %.1f N/s, |taudot| %.1f Nm/s\n",
              plan.duration_s, settled_at - t_cmd, max_f.x(), max_f.y(), max_f.z(), max_tau.x(),
              max_tau.y(), max_tau.z(), max_fdot, max_taudot);
  ASSERT_GT(settled_at, 0.0) << "never settled";
  EXPECT_LT(settled_at - t_cmd, plan.duration_s + 0.5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(max_f(k), np.f_max_B_N(k) * (1 + 1e-6)) << k;
    EXPECT_LE(max_tau(k), np.tau_max_B_Nm(k) * (1 + 1e-6)) << k;
  }
  EXPECT_LE(max_fdot, np.fdot_max_B_N_s.maxCoeff() * (1 + 1e-6));
  EXPECT_LE(max_taudot, np.taudot_max_B_Nm_s.maxCoeff() * (1 + 1e-6));
  EXPECT_GT(max_f.head<2>().maxCoeff(), 0.7 * 0.8 * 40.0);  // the go-to used the lateral force
}

}  // namespace
}  // namespace omav::nmpc
