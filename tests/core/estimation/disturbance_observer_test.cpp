#include "core/estimation/disturbance_observer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.11, 0.18).asDiagonal();
  return P;
}

TEST(DisturbanceObserver, FirstValidSampleInitialisesThenNewSamplesAreFused) {
  DisturbanceObserver obs(model(), DisturbanceEkfParams{});
  const Wrench hover = hover_wrench(model(), Quat::Identity());
  obs.step(0.0, hover);
  EXPECT_FALSE(obs.initialised());
  EXPECT_EQ(obs.disturbance().df_W_N.norm(), 0.0);
  RigidBodyState z;
  z.p_W_m = Vec3(1.0, 2.0, 3.0);
  obs.on_measurement(z, 0.0, 1, false);  // invalid: ignored
  EXPECT_FALSE(obs.initialised());
  EXPECT_EQ(obs.counters().samples_invalid, 1u);
  obs.on_measurement(z, 0.0, 2, true);
  ASSERT_TRUE(obs.initialised());
  EXPECT_EQ(obs.ekf().state().p_W_m, z.p_W_m);
  for (int k = 1; k <= 10; ++k) {
    obs.step(0.005 * k, hover);
    obs.on_measurement(z, 0.005 * k, static_cast<std::uint32_t>(2 + (k + 1) / 2), true);
  }
  EXPECT_EQ(obs.counters().samples_fused, 5u);
  EXPECT_EQ(obs.counters().samples_repeated, 5u);  // every other step sees the same seq
  EXPECT_EQ(obs.ekf().counters().predictions, 10u);
  EXPECT_EQ(obs.ekf().counters().accepted, 10u);  // pose + twist per fused sample
}

TEST(DisturbanceObserver, LateSamplesAreNotFusedAndCounted) {
  DisturbanceEkfParams p;
  p.max_measurement_age_s = 0.05;
  DisturbanceObserver obs(model(), p);
  const Wrench hover = hover_wrench(model(), Quat::Identity());
  obs.step(0.0, hover);
  obs.on_measurement(RigidBodyState{}, 0.0, 1, true);
  obs.step(0.2, hover);
  obs.on_measurement(RigidBodyState{}, 0.1, 2, true);           // 100 ms old: late
  obs.on_measurement(RigidBodyState{}, std::nan(""), 3, true);  // unusable stamp: late
  obs.on_measurement(RigidBodyState{}, 0.17, 4, true);          // 30 ms old: fused
  EXPECT_EQ(obs.counters().samples_late, 2u);
  EXPECT_EQ(obs.counters().samples_fused, 1u);
}

TEST(DisturbanceObserver, StepAndMeasurementDoNotAllocate) {
  DisturbanceObserver obs(model(), DisturbanceEkfParams{});
  const Wrench hover = hover_wrench(model(), Quat::Identity());
  obs.step(0.0, hover);
  obs.on_measurement(RigidBodyState{}, 0.0, 0, true);
  test::HeapGuard g;
  for (std::uint32_t k = 1; k < 200; ++k) {
    obs.step(0.005 * k, hover);
    obs.on_measurement(RigidBodyState{}, 0.005 * k, k / 2, true);
  }
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(obs.ekf().counters().predictions, 199u);
}

}  // namespace
}  // namespace omav
