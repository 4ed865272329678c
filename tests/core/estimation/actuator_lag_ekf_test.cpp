// The actuator-lag variant of the disturbance EKF (issue 16; disturbance_ekf.hpp): the wrench
// acting on the body follows the input through a first-order lag.
#include <gtest/gtest.h>

#include <cmath>

#include "core/estimation/disturbance_ekf.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return P;
}

DisturbanceEkfParams with_lag(double tau_a) {
  DisturbanceEkfParams p;
  p.actuator_time_constant_s = tau_a;
  return p;
}

TEST(ActuatorLagEkf, ForceStepActsThroughTheLagAndVelocityIsItsExactIntegral) {
  // Level at rest, hover wrench, then +0.9 N along body x from t = 0 (prediction only).
  // Hand derivation: u_a(t) = 0.9 (1 − e^{−t/τ}); v_x(t) = (0.9/m)(t − τ(1 − e^{−t/τ}));
  // p_x(t) = (0.9/m)(t²/2 − τ t + τ²(1 − e^{−t/τ})).
  const double tau = 0.02, dF = 0.9, m = 4.5;
  DisturbanceEkf ekf(model(), with_lag(tau));
  ekf.reset(RigidBodyState{});
  Wrench u = hover_wrench(model(), Quat::Identity());
  u.f_B_N.x() += dF;
  for (int k = 0; k < 20; ++k) ekf.predict(u, 0.005);
  const double t = 0.1, e = std::exp(-t / tau);
  EXPECT_NEAR(ekf.acting_wrench().f_B_N.x(), dF * (1.0 - e), 1e-12);
  // Each sub-step uses the exact mean of u_a, so the velocity (linear in ∫u_a) is exact.
  EXPECT_NEAR(ekf.state().v_B_m_s.x(), dF / m * (t - tau * (1.0 - e)), 1e-12);
  // Position: the mean held over 5 ms differs from u_a inside the step (O(h²) per step).
  const double p_exact = dF / m * (t * t / 2.0 - tau * t + tau * tau * (1.0 - e));
  EXPECT_NEAR(ekf.state().p_W_m.x(), p_exact, 1e-2 * p_exact);
  EXPECT_NEAR(ekf.state().v_B_m_s.tail<2>().norm(), 0.0, 1e-12);
}

TEST(ActuatorLagEkf, WithoutTheLagTheInputActsAtOnceAsInThePaper) {
  DisturbanceEkf ekf(model(), with_lag(0.0));
  ekf.reset(RigidBodyState{});
  Wrench u = hover_wrench(model(), Quat::Identity());
  u.f_B_N.x() += 0.9;
  for (int k = 0; k < 20; ++k) ekf.predict(u, 0.005);
  EXPECT_NEAR(ekf.acting_wrench().f_B_N.x(), 0.9, 1e-15);
  EXPECT_NEAR(ekf.state().v_B_m_s.x(), 0.9 / 4.5 * 0.1, 1e-12);
}

TEST(ActuatorLagEkf, LongerPredictionsSplitIntoSubstepsGiveTheSameLag) {
  // 0.1 s in one call (ten 10 ms sub-steps) vs twenty 5 ms calls: the lag state is exact for
  // any split (e^{−a}e^{−b} = e^{−(a+b)}).
  const double tau = 0.02;
  DisturbanceEkf one(model(), with_lag(tau)), many(model(), with_lag(tau));
  one.reset(RigidBodyState{});
  many.reset(RigidBodyState{});
  Wrench u = hover_wrench(model(), Quat::Identity());
  u.tau_B_Nm.z() += 0.3;
  one.predict(u, 0.1);
  for (int k = 0; k < 20; ++k) many.predict(u, 0.005);
  EXPECT_NEAR((one.acting_wrench().stacked() - many.acting_wrench().stacked()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(one.acting_wrench().tau_B_Nm.z(), 0.3 * (1.0 - std::exp(-5.0)), 1e-12);
  // ẇ_z = τ_a/J_zz integrates to the same rate either way (exact means).
  EXPECT_NEAR(one.state().w_B_rad_s.z(), many.state().w_B_rad_s.z(), 1e-12);
}

TEST(ActuatorLagEkf, ResyncPutsTheActuatorsOnTheHeldCommand) {
  DisturbanceEkf ekf(model(), with_lag(0.02));
  ekf.reset(RigidBodyState{});
  Wrench u = hover_wrench(model(), Quat::Identity());
  u.f_B_N.y() += 2.0;
  ekf.predict(u, 0.005);
  EXPECT_LT(ekf.acting_wrench().f_B_N.y(), 2.0 * 0.25);
  ASSERT_TRUE(ekf.resync(RigidBodyState{}));
  EXPECT_NEAR(ekf.acting_wrench().f_B_N.y(), 2.0, 1e-15);
}

TEST(ActuatorLagEkf, PredictDoesNotAllocate) {
  DisturbanceEkf ekf(model(), with_lag(0.02));
  ekf.reset(RigidBodyState{});
  const Wrench u = hover_wrench(model(), Quat::Identity());
  test::HeapGuard g;
  for (int k = 0; k < 50; ++k) {
    ekf.predict(u, 0.005);
    ekf.update_twist(Vec3::Zero(), Vec3::Zero());
  }
  EXPECT_EQ(g.count(), 0u);
}

}  // namespace
}  // namespace omav
