// Issue 3 acceptance in the closed loop (omav_sim's lock-step simulation with actuator
// dynamics and sensor noise): tracking against PD, bounds over whole runs, the laterally
// constrained translation of paper Fig. 10, and the wrench-rate bound's effect on tilt rates.
#include <gtest/gtest.h>

#include <cstdio>

#include "app/omav_sim/sim_runner.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

SimRun run(const std::string& controller, const std::string& scenario, bool disturbances,
           const std::vector<std::string>& overrides = {}, bool cpu_deadline = false) {
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  for (const auto& o : overrides) root.set_override(o);
  SimOptions o;
  o.controller = controller;
  o.scenario = scenario;
  o.disturbances = disturbances;
  o.nmpc_cpu_deadline = cpu_deadline;
  return run_simulation(root, o);
}

// Bounds as the shipped config states them (vehicle.wrench_limits, nmpc.bounds).
const Vec3 kForceMax(40.0, 40.0, 90.0), kTorqueMax(6.0, 6.0, 4.0);
const Vec3 kForceRateMax(200.0, 200.0, 200.0), kTorqueRateMax(40.0, 40.0, 40.0);
constexpr double kTol = 1e-6;  // interior-point tolerance

void expect_within_bounds(const SimRun& r, const Vec3& f_max) {
  for (const auto& s : r.log.samples()) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_LE(std::abs(s.wrench_cmd(k)), f_max(k) * (1 + kTol) + kTol) << "f" << k << " t=" << s.t_s;
      ASSERT_LE(std::abs(s.wrench_cmd(3 + k)), kTorqueMax(k) * (1 + kTol) + kTol) << "tau" << k << " t=" << s.t_s;
      ASSERT_LE(std::abs(s.wrench_rate_cmd(k)), kForceRateMax(k) * (1 + kTol)) << "fdot" << k << " t=" << s.t_s;
      ASSERT_LE(std::abs(s.wrench_rate_cmd(3 + k)), kTorqueRateMax(k) * (1 + kTol)) << "taudot" << k << " t=" << s.t_s;
    }
  }
}

TEST(NmpcClosedLoop, FigureEightBeatsPdOnEveryAxisWithinTheIssueBounds) {
  const SimRun nmpc = run("nmpc", "figure8", false);
  const SimRun pd = run("pd", "figure8", false);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(nmpc.metrics.position[k].rmse, 0.01) << k;
    EXPECT_LE(nmpc.metrics.attitude[k].rmse, 0.5) << k;
    EXPECT_LT(nmpc.metrics.position[k].rmse, pd.metrics.position[k].rmse) << k;
    EXPECT_LT(nmpc.metrics.attitude[k].rmse, pd.metrics.attitude[k].rmse) << k;
  }
  expect_within_bounds(nmpc, kForceMax);
}

TEST(NmpcClosedLoop, BoundsHoldOverTheWholeDisturbedRun) {
  expect_within_bounds(run("nmpc-ekf", "figure8", true), kForceMax);
  expect_within_bounds(run("nmpc", "figure8-fast", true), kForceMax);
}

TEST(NmpcClosedLoop, LaterallyBoundedTranslationNeverExceedsTheBoundAndConverges) {
  // Paper Fig. 10: |f_x|, |f_y| ≤ m·a_max, a_max = 0.2 m/s², m = 4.5 kg → 0.9 N.
  const double f_lat = 4.5 * 0.2;
  const SimRun r = run("nmpc", "translation", false,
                       {"nmpc.bounds.force_max_B_N=[0.9, 0.9, 90.0]"});
  expect_within_bounds(r, Vec3(f_lat, f_lat, 90.0));
  // The reference asks for more than 0.9 N laterally at its peaks (1.0 m·(2π/10)² ·4.5 kg
  // = 1.8 N), so the bound is active: the vehicle tilts to borrow vertical thrust.
  double peak = 0.0;
  for (const auto& s : r.log.samples()) peak = std::max(peak, std::abs(s.wrench_cmd(0)));
  EXPECT_GT(peak, 0.99 * f_lat);
  EXPECT_GT(r.metrics.attitude[1].max_abs, 1.0);  // pitch used to accelerate [deg]
  // Still tracks: cm-level everywhere and the final error small.
  for (int k = 0; k < 3; ++k) EXPECT_LE(r.metrics.position[k].rmse, 0.02) << k;
  const auto& last = r.log.samples().back();
  EXPECT_LT((last.p_W_m - last.p_ref_W_m).norm(), 0.02);
}

// Issue 14 item 3 through the whole stack: the controller factory gives the NMPC its
// deadline clock (the thread's CPU time), so nmpc.qp_feedback_budget_us acts in omav_sim (and
// omav_fc). A 1 µs budget ends every solve after its first (prepared) interior-point
// iteration; on the laterally bounded translation, where the bound is active and the QP needs
// more, that is an early exit on many ticks, counted in metrics.json, and still no bound is
// left and the tracking stays close to the converged run's.
TEST(NmpcClosedLoop, ConfiguredFeedbackDeadlineEndsActiveBoundSolvesKeepsEveryBoundAndIsCounted) {
  const double f_lat = 4.5 * 0.2;
  const std::string bound = "nmpc.bounds.force_max_B_N=[0.9, 0.9, 90.0]";
  // With the CPU clock as omav_fc runs it (--nmpc-cpu-deadline); a 1 us budget ends every
  // active-bound solve after its first iteration, on any host load.
  const SimRun full = run("nmpc", "translation", false, {bound, "nmpc.qp_feedback_budget_us=0"}, true);
  const SimRun cut = run("nmpc", "translation", false, {bound, "nmpc.qp_feedback_budget_us=1"}, true);
  // Without the clock (omav_sim's default) the budget is inert: the run is deterministic.
  const SimRun inert = run("nmpc", "translation", false, {bound, "nmpc.qp_feedback_budget_us=1"});
  EXPECT_EQ(inert.metrics.nmpc_deadline_exits, 0u);
  EXPECT_EQ(inert.metrics.position[0].rmse, full.metrics.position[0].rmse);
  EXPECT_EQ(full.metrics.nmpc_deadline_exits, 0u);
  EXPECT_GT(cut.metrics.nmpc_deadline_exits, 50u);
  EXPECT_GE(cut.metrics.nmpc_not_converged, cut.metrics.nmpc_deadline_exits);
  std::printf("translation, |f_xy| <= 0.9 N: deadline exits %llu of %llu not converged; RMSE p "
              "[%.2f %.2f %.2f] mm vs converged [%.2f %.2f %.2f] mm\n",
              static_cast<unsigned long long>(cut.metrics.nmpc_deadline_exits),
              static_cast<unsigned long long>(cut.metrics.nmpc_not_converged),
              1e3 * cut.metrics.position[0].rmse, 1e3 * cut.metrics.position[1].rmse,
              1e3 * cut.metrics.position[2].rmse, 1e3 * full.metrics.position[0].rmse,
              1e3 * full.metrics.position[1].rmse, 1e3 * full.metrics.position[2].rmse);
  expect_within_bounds(cut, Vec3(f_lat, f_lat, 90.0));
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(cut.metrics.position[k].rmse, 2.0 * full.metrics.position[k].rmse + 5e-4) << k;
    EXPECT_LE(cut.metrics.attitude[k].rmse, 2.0 * full.metrics.attitude[k].rmse + 0.05) << k;
  }
  const auto& last = cut.log.samples().back();
  EXPECT_LT((last.p_W_m - last.p_ref_W_m).norm(), 0.02);
}

TEST(NmpcClosedLoop, TiltRateStaysBelowTheServoLimitAndRelaxingTheRatePenaltyBreaksIt) {
  // eq. (8): tilt rates follow wrench rates. With the shipped rate bounds and weights the
  // figure eight's commanded tilt rate stays below the 3 rad/s servo limit; with the rate
  // bounds relaxed and R ≈ 0 it does not.
  const SimRun bounded = run("nmpc", "figure8", false);
  EXPECT_LT(bounded.metrics.max_tilt_rate_rad_s, bounded.metrics.tilt_rate_limit_rad_s);
  const SimRun relaxed = run("nmpc", "figure8", false,
                             {"nmpc.bounds.force_rate_max_B_N_s=[1.0e4, 1.0e4, 1.0e4]",
                              "nmpc.bounds.torque_rate_max_B_Nm_s=[1.0e4, 1.0e4, 1.0e4]",
                              "nmpc.weights.r_force_rate=[1.0e-6, 1.0e-6, 1.0e-6]",
                              "nmpc.weights.r_torque_rate=[1.0e-6, 1.0e-6, 1.0e-6]"});
  EXPECT_GT(relaxed.metrics.max_tilt_rate_rad_s, 2.0 * relaxed.metrics.tilt_rate_limit_rad_s);
}

TEST(NmpcClosedLoop, ActiveRateBoundCapsTheTiltRateOnTheFastFigureEight) {
  // figure8-fast with the shipped bounds demands more than the servo can do; an active
  // force-rate bound of 40 N/s brings the commanded tilt rate under the limit.
  const SimRun loose = run("nmpc", "figure8-fast", false);
  const SimRun tight = run("nmpc", "figure8-fast", false,
                           {"nmpc.bounds.force_rate_max_B_N_s=[40.0, 40.0, 40.0]"});
  EXPECT_GT(loose.metrics.max_tilt_rate_rad_s, loose.metrics.tilt_rate_limit_rad_s);
  EXPECT_LT(tight.metrics.max_tilt_rate_rad_s, tight.metrics.tilt_rate_limit_rad_s);
  for (const auto& s : tight.log.samples())
    for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(s.wrench_rate_cmd(k)), 40.0 * (1 + kTol));
}

TEST(NmpcClosedLoop, ApplyingTheWrenchDueNowBeatsHoldingF1) {
  // The issue's "Applying the result": interpolating f_0 + u_0 (t − t_0) vs the paper's f_1 held.
  const SimRun interp = run("nmpc", "figure8", false);
  const SimRun zoh = run("nmpc", "figure8", false, {"nmpc.apply=zoh"});
  EXPECT_LT(interp.metrics.position[0].rmse, zoh.metrics.position[0].rmse);
  EXPECT_LT(interp.metrics.max_tilt_rate_rad_s, zoh.metrics.max_tilt_rate_rad_s);
}

TEST(NmpcEkfClosedLoop, RemovesTheYawOffsetAndBeatsNmpcAndPd) {
  // Paper Fig. 8 in simulation with the default disturbances and mismatch.
  const SimRun ekf = run("nmpc-ekf", "figure8", true);
  const SimRun nmpc = run("nmpc", "figure8", true);
  const SimRun pd = run("pd", "figure8", true);
  EXPECT_GT(nmpc.metrics.attitude[0].median_abs, 2.0);  // the unmodeled yaw torque's offset [deg]
  EXPECT_LT(5.0 * ekf.metrics.attitude[0].median_abs, nmpc.metrics.attitude[0].median_abs);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(ekf.metrics.position[k].rmse, nmpc.metrics.position[k].rmse) << k;
    EXPECT_LT(ekf.metrics.position[k].rmse, pd.metrics.position[k].rmse) << k;
  }
}

}  // namespace
}  // namespace omav::simrun
