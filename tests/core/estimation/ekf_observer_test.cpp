#include "core/estimation/ekf_observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.11, 0.18).asDiagonal();
  return P;
}

TEST(EkfObserver, EstimatesAConstantWorldForceThroughTheInterface) {
  // Open loop: hover wrench, plant pushed by Δf_W = [0.9, 0, 0] N; samples are exact.
  std::unique_ptr<DisturbanceObserver> obs =
      std::make_unique<EkfObserver>(model(), DisturbanceEkfParams{});
  RigidBodyState x;
  obs->reset(x);
  Disturbance d;
  d.df_W_N = Vec3(0.9, 0.0, 0.0);
  const Wrench hover = hover_wrench(model(), Quat::Identity());
  for (int k = 0; k < 400; ++k) {  // 2 s at 200 Hz
    EXPECT_TRUE(obs->update(x));
    obs->predict(hover, 0.005);
    x = rigid_body_rk4(model(), x, hover, d, 0.005);
  }
  EXPECT_NEAR((obs->estimate().df_W_N - d.df_W_N).norm(), 0.0, 0.01);
  EXPECT_NEAR(obs->estimate().dtau_B_Nm.norm(), 0.0, 1e-3);
  EXPECT_STREQ(obs->name(), "ekf");
}

TEST(EkfObserver, RejectedSamplesReturnFalseAndLateOnesAreNotFused) {
  DisturbanceEkfParams p;
  p.max_measurement_age_s = 0.05;
  EkfObserver obs(model(), p);
  RigidBodyState x;
  obs.reset(x);
  RigidBodyState far = x;
  far.p_W_m.x() = 10.0;
  EXPECT_FALSE(obs.update(far));
  EXPECT_EQ(obs.ekf().counters().rejected_gate, 1u);
  EXPECT_FALSE(obs.update_with_age(x, 0.1));
  EXPECT_FALSE(obs.update_with_age(x, std::nan("")));
  EXPECT_EQ(obs.late_samples(), 2u);
  EXPECT_TRUE(obs.update_with_age(x, 0.01));
  EXPECT_EQ(obs.ekf().counters().accepted, 3u);  // twist of `far`, pose+twist of the last
}

// A state that really moved (10 m, held) is rejected by the gate gate_recovery_samples − 1
// times in a row; the next one is fused ungated by the lock-out recovery, and that sample counts as accepted
// (the controller behind a GatedStateInput must follow the filter). health() counts per sample.
TEST(EkfObserver, LockOutRecoveryCountsAsAcceptedAndHealthCountsEachSample) {
  DisturbanceEkfParams p;
  p.gate_recovery_samples = 4;
  EkfObserver obs(model(), p);
  RigidBodyState x;
  obs.reset(x);
  RigidBodyState moved = x;
  moved.p_W_m.x() = 10.0;
  for (int k = 0; k + 1 < p.gate_recovery_samples; ++k) EXPECT_FALSE(obs.update(moved)) << k;
  EXPECT_TRUE(obs.update(moved));
  EXPECT_EQ(obs.ekf().counters().accepted_recovery, 1u);
  EXPECT_NEAR(obs.ekf().state().p_W_m.x(), 10.0, 0.5);  // the filter followed the move
  EXPECT_FALSE(obs.update_with_age(moved, 1.0));
  const ObserverHealth h = obs.health();
  EXPECT_EQ(h.accepted, 1u);
  EXPECT_EQ(h.rejected, static_cast<std::uint64_t>(p.gate_recovery_samples - 1));
  EXPECT_EQ(h.late, 1u);
}

// pose_accepted() tells a pose outlier (a bad sample: withheld from the controllers) from a
// twist rejected alone (the filter's model mismatch: the controllers may fly on it).
TEST(EkfObserver, PoseAcceptedSeparatesAPoseOutlierFromATwistOnlyRejection) {
  EkfObserver obs(model(), DisturbanceEkfParams{});
  RigidBodyState x;
  obs.reset(x);
  RigidBodyState spin = x;
  spin.w_B_rad_s.z() = 5.0;  // the twist alone is far off
  EXPECT_FALSE(obs.update(spin));
  EXPECT_TRUE(obs.pose_accepted());
  RigidBodyState far = x;
  far.p_W_m.y() = 3.0;  // the pose is far off
  EXPECT_FALSE(obs.update(far));
  EXPECT_FALSE(obs.pose_accepted());
  EXPECT_TRUE(obs.update(x));
  EXPECT_TRUE(obs.pose_accepted());
  EXPECT_FALSE(obs.update_with_age(x, 1.0));  // late: nothing fused, not for the controllers
  EXPECT_FALSE(obs.pose_accepted());
  EXPECT_TRUE(obs.resync(far));                // after a gap: taken as it is
  EXPECT_TRUE(obs.pose_accepted());
  EXPECT_EQ(obs.health().resyncs, 1u);
}

TEST(EkfObserver, PredictAndUpdateDoNotAllocate) {
  EkfObserver obs(model(), DisturbanceEkfParams{});
  DisturbanceObserver& o = obs;
  o.reset(RigidBodyState{});
  const Wrench hover = hover_wrench(model(), Quat::Identity());
  test::HeapGuard g;
  for (int k = 0; k < 200; ++k) {
    o.predict(hover, 0.005);
    o.update(RigidBodyState{});
    (void)o.estimate();
  }
  EXPECT_EQ(g.count(), 0u);
}

}  // namespace
}  // namespace omav
