// Closed-loop hover with the disturbance EKF in the loop (issue 4 acceptance):
// constant 0.5 N·m yaw torque, world force [1.0, −0.5, −2.0] N and a 5 % mass mismatch.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim_hal/hover/hover_sim.hpp"

namespace omav {
namespace {

ekfsim::HoverSimConfig issue_case(std::uint64_t seed) {
  ekfsim::HoverSimConfig c;
  c.model.mass_kg = 4.5;
  c.model.J_B_kg_m2 = Vec3(0.10, 0.11, 0.18).asDiagonal();
  c.mass_factor = 1.05;  // the true vehicle is 5 % heavier than the controller's model
  c.d_true.df_W_N = Vec3(1.0, -0.5, -2.0);
  c.d_true.dtau_B_Nm = Vec3(0.0, 0.0, 0.5);
  c.seed = seed;
  return c;
}

double force_error(const ekfsim::HoverSim& s) {
  return (s.ekf().disturbance().df_W_N - s.effective_disturbance().df_W_N).norm();
}
double torque_error(const ekfsim::HoverSim& s) {
  return (s.ekf().disturbance().dtau_B_Nm - s.effective_disturbance().dtau_B_Nm).norm();
}

TEST(EkfHover, EffectiveDisturbanceAtHoverIsTheHandDerivedValue) {
  // Hand derivation (sim_hal/hover/hover_sim.hpp): Δf̂_W = Δf_W − (m_t − m) g e_z = [1, −0.5, −2 − 0.225·9.81].
  ekfsim::HoverSim s(issue_case(1));
  while (s.t_s() < 6.0) s.step();
  const Vec3 expected(1.0, -0.5, -2.0 - 0.05 * 4.5 * 9.81);
  EXPECT_NEAR((s.effective_disturbance().df_W_N - expected).norm(), 0.0, 0.02);
  EXPECT_NEAR((s.ekf().disturbance().df_W_N - expected).norm(), 0.0, 0.05 * expected.norm());
}

TEST(EkfHover, EstimatesConvergeWithinFivePercentInTwoSeconds) {
  double worst_settle_f = 0.0, worst_settle_t = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ekfsim::HoverSim s(issue_case(seed));
    double settle_f = 0.0, settle_t = 0.0;  // last time the error was outside 5 %
    double max_f_after2 = 0.0, max_t_after2 = 0.0;
    while (s.t_s() < 8.0) {
      s.step();
      const double bf = 0.05 * s.effective_disturbance().df_W_N.norm();
      const double bt = 0.05 * s.effective_disturbance().dtau_B_Nm.norm();
      const double ef = force_error(s), et = torque_error(s);
      if (ef > bf) settle_f = s.t_s();
      if (et > bt) settle_t = s.t_s();
      if (s.t_s() >= 2.0) {
        max_f_after2 = std::max(max_f_after2, ef / bf);
        max_t_after2 = std::max(max_t_after2, et / bt);
      }
    }
    EXPECT_LE(max_f_after2, 1.0) << "seed " << seed << ": force error / 5 % bound after 2 s";
    EXPECT_LE(max_t_after2, 1.0) << "seed " << seed << ": torque error / 5 % bound after 2 s";
    worst_settle_f = std::max(worst_settle_f, settle_f);
    worst_settle_t = std::max(worst_settle_t, settle_t);
    std::cout << "seed " << seed << ": settled within 5 % at force " << settle_f << " s, torque "
              << settle_t << " s; max error after 2 s: force " << 100.0 * 0.05 * max_f_after2
              << " %, torque " << 100.0 * 0.05 * max_t_after2 << " %\n";
  }
  EXPECT_LE(worst_settle_f, 2.0);
  EXPECT_LE(worst_settle_t, 2.0);
}

TEST(EkfHover, OutliersAreRejectedCountedAndTrackingContinues) {
  ekfsim::HoverSim s(issue_case(7));
  while (s.t_s() < 3.0) s.step();
  const EkfCounters before = s.ekf().counters();

  auto next_measurement = [&s]() {
    do s.step(); while (!s.measured());
  };
  s.corrupt_next(Vec3::Zero(), Vec3::Zero(), true);  // NaN velocity
  next_measurement();
  EXPECT_EQ(s.pose_result(), EkfUpdateResult::kAccepted);
  EXPECT_EQ(s.twist_result(), EkfUpdateResult::kRejectedNaN);
  s.corrupt_next(Vec3(10.0, 0.0, 0.0), Vec3::Zero(), false);  // 10 m position jump
  next_measurement();
  EXPECT_EQ(s.pose_result(), EkfUpdateResult::kRejectedGate);
  EXPECT_EQ(s.twist_result(), EkfUpdateResult::kAccepted);
  s.corrupt_next(Vec3::Zero(), Vec3(0.0, 0.0, M_PI / 2.0), false);  // 90° attitude jump
  next_measurement();
  EXPECT_EQ(s.pose_result(), EkfUpdateResult::kRejectedGate);
  s.corrupt_next(Vec3::Zero(), Vec3(M_PI / 2.0, 0.0, 0.0), false);  // 90° about x
  next_measurement();
  EXPECT_EQ(s.pose_result(), EkfUpdateResult::kRejectedGate);

  const EkfCounters& c = s.ekf().counters();
  EXPECT_EQ(c.rejected_nan - before.rejected_nan, 1u);
  EXPECT_EQ(c.rejected_gate - before.rejected_gate, 3u);
  EXPECT_TRUE(s.ekf().nominal().x.packed().allFinite());
  EXPECT_TRUE(s.ekf().covariance().allFinite());

  // The vehicle keeps hovering and the estimate stays within 5 %.
  while (s.t_s() < 5.0) {
    s.step();
    EXPECT_LT(s.truth().x.p_W_m.norm(), 0.02);
    EXPECT_LT(quat_log(s.truth().x.q_WB).norm(), 0.01);
    EXPECT_LE(force_error(s), 0.05 * s.effective_disturbance().df_W_N.norm());
  }
  EXPECT_EQ(c.rejected_gate - before.rejected_gate, 3u);  // no spurious rejections after
}

TEST(EkfHover, DisturbanceStepTripsTheGateLockOutRecoveryAndReconverges) {
  // A sudden 2 N / 0.3 N·m step is far outside what the random-walk model (eq. 17) expects:
  // the innovations exceed the gate for consecutive samples. Without recovery the filter would
  // reject every later sample (prediction only, the vehicle drifts off); with it the lock-out
  // is detected, P re-inflated and the estimate re-converges.
  ekfsim::HoverSim s(issue_case(3));
  while (s.t_s() < 3.0) s.step();
  ASSERT_EQ(s.ekf().counters().gate_recoveries, 0u);
  Disturbance d = issue_case(3).d_true;
  d.df_W_N += Vec3(2.0, 0.0, 0.0);
  d.dtau_B_Nm += Vec3(0.0, 0.0, 0.3);
  s.set_true_disturbance(d);
  double max_pos_err = 0.0;
  while (s.t_s() < 4.0) {
    s.step();
    max_pos_err = std::max(max_pos_err, s.truth().x.p_W_m.norm());
  }
  EXPECT_GE(s.ekf().counters().gate_recoveries, 1u);
  while (s.t_s() < 6.0) {
    s.step();
    max_pos_err = std::max(max_pos_err, s.truth().x.p_W_m.norm());
    EXPECT_LE(force_error(s), 0.05 * s.effective_disturbance().df_W_N.norm()) << s.t_s();
    EXPECT_LE(torque_error(s), 0.05 * s.effective_disturbance().dtau_B_Nm.norm()) << s.t_s();
  }
  std::cout << "step: " << s.ekf().counters().gate_recoveries << " lock-out recoveries, "
            << s.ekf().counters().accepted_recovery << " ungated samples, max position error "
            << max_pos_err << " m\n";
  EXPECT_LT(max_pos_err, 0.2);
}

TEST(EkfHover, WithoutLockOutRecoveryTheSameStepLocksTheFilterOut) {
  // Negative control for the test above: recovery disabled (1000 samples = 5 s).
  ekfsim::HoverSimConfig c = issue_case(3);
  c.ekf.gate_recovery_samples = 1000;
  ekfsim::HoverSim s(c);
  while (s.t_s() < 3.0) s.step();
  Disturbance d = c.d_true;
  d.df_W_N += Vec3(2.0, 0.0, 0.0);
  d.dtau_B_Nm += Vec3(0.0, 0.0, 0.3);
  s.set_true_disturbance(d);
  while (s.t_s() < 4.0) s.step();
  EXPECT_GT(s.ekf().counters().rejected_gate, 150u);  // nearly every sample of the last second
  EXPECT_GT(torque_error(s), 0.05 * s.effective_disturbance().dtau_B_Nm.norm());
}

}  // namespace
}  // namespace omav
