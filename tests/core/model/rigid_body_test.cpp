#include "core/model/rigid_body.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams params() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.11, 0.18).asDiagonal();
  return P;
}

TEST(RigidBody, HoverWrenchHoldsStillAtAnyAttitude) {
  const RigidBodyParams P = params();
  RigidBodyState s;
  s.q_WB = quat_from_euler_zyx(0.7, 0.4, -0.9);
  const Vec13 xdot = rigid_body_derivative(P, s.packed(), hover_wrench(P, s.q_WB), {});
  EXPECT_NEAR(xdot.norm(), 0.0, 1e-12);
}

TEST(RigidBody, FreeFallAcceleratesAtGravity) {
  const RigidBodyParams P = params();
  RigidBodyState s;
  s.q_WB = quat_from_euler_zyx(0.0, 0.5, 0.0);
  for (int i = 0; i < 100; ++i) s = rigid_body_rk4(P, s, {}, {}, 0.01);  // 1 s
  EXPECT_NEAR(s.v_W_m_s().z(), -9.81, 1e-9);
  EXPECT_NEAR(s.p_W_m.z(), -0.5 * 9.81, 1e-9);
}

TEST(RigidBody, WorldForceDisturbanceActsInWorldFrame) {
  const RigidBodyParams P = params();
  RigidBodyState s;
  s.q_WB = quat_from_euler_zyx(1.0, 0.3, 0.2);
  Disturbance d;
  d.df_W_N = Vec3(1.0, -0.5, -2.0);
  const Vec13 xdot = rigid_body_derivative(P, s.packed(), hover_wrench(P, s.q_WB), d);
  // At rest, v̇_W = R v̇_B = Δf_W / m.
  EXPECT_NEAR((s.q_WB * Vec3(xdot.segment<3>(3)) - d.df_W_N / P.mass_kg).norm(), 0.0, 1e-12);
}

TEST(RigidBody, TorqueFreeRotationConservesEnergyAndAngularMomentum) {
  const RigidBodyParams P = params();
  RigidBodyState s;
  s.w_B_rad_s = Vec3(0.3, 2.0, 0.1);  // near the unstable intermediate axis
  const Vec3 L0_W = s.q_WB * (P.J_B_kg_m2 * s.w_B_rad_s);
  const double E0 = s.w_B_rad_s.dot(P.J_B_kg_m2 * s.w_B_rad_s);
  // Gravity cancelled by a hover force so only rotation evolves.
  for (int i = 0; i < 2000; ++i) s = rigid_body_rk4(P, s, hover_wrench(P, s.q_WB), {}, 1e-3);
  const Vec3 L_W = s.q_WB * (P.J_B_kg_m2 * s.w_B_rad_s);
  EXPECT_NEAR((L_W - L0_W).norm(), 0.0, 1e-8);
  EXPECT_NEAR(s.w_B_rad_s.dot(P.J_B_kg_m2 * s.w_B_rad_s), E0, 1e-8);
  EXPECT_NEAR(s.q_WB.norm(), 1.0, 1e-15);
}

TEST(RigidBody, StepDoesNotAllocate) {
  const RigidBodyParams P = params();
  RigidBodyState s;
  test::HeapGuard guard;
  for (int i = 0; i < 10; ++i) s = rigid_body_rk4(P, s, {}, {}, 1e-3);
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace omav
