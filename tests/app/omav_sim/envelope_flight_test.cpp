// The actuator envelope in the NMPC (nmpc.wrench_constraints: envelope, docs/envelope.md) in
// the closed loop: omav_sim's lock-step simulation (rotor and servo lags, noise, the default
// disturbances), box and envelope flown on the same seed.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "app/omav_sim/sim_runner.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

SimRun run(const std::string& scenario, const std::string& constraints,
           const std::vector<std::string>& overrides = {}) {
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  root.set_override("nmpc.wrench_constraints=" + constraints);
  for (const auto& s : overrides) root.set_override(s);
  SimOptions o;
  o.controller = "nmpc-ekf";
  o.scenario = scenario;
  return run_simulation(root, o);
}

void print(const char* what, const SimRun& r) {
  std::printf("%-28s saturated %5.1f %%  position RMSE x %.1f y %.1f z %.1f mm  attitude RMSE %.2f deg"
              "  max servo rate %.2f rad/s  NMPC compute p50 %.3f p99 %.3f ms\n",
              what, 100.0 * r.metrics.saturated_fraction, 1e3 * r.metrics.position[0].rmse,
              1e3 * r.metrics.position[1].rmse, 1e3 * r.metrics.position[2].rmse,
              r.metrics.attitude_angle.rmse, r.metrics.max_servo_rate_rad_s,
              r.metrics.compute_ms.p50, r.metrics.compute_ms.p99);
}

// The saturating variant (config/omav.yaml, nmpc.wrench_constraints): a 10 kg vehicle (hover
// at 86 % of the units' thrust) with the vertical force box raised to carry it, on the fast
// figure eight. The box admits wrenches no allocation can produce: the allocation scales
// them down, the NMPC's prediction is wrong, and the vehicle is lost. The envelope flies it.
TEST(EnvelopeFlight, HeavyVehicleSaturatesWithTheBoxAndNeverWithTheEnvelope) {
  const std::vector<std::string> heavy = {"vehicle.mass_kg=10.0",
                                          "vehicle.wrench_limits.force_N=[40.0, 40.0, 115.0]"};
  const SimRun box = run("figure8-fast", "box", heavy);
  const SimRun env = run("figure8-fast", "envelope", heavy);
  print("heavy figure8-fast, box", box);
  print("heavy figure8-fast, envelope", env);
  EXPECT_GT(box.metrics.saturated_fraction, 0.1);
  EXPECT_EQ(env.metrics.saturated_fraction, 0.0);
  EXPECT_EQ(env.metrics.nmpc_not_converged, std::uint64_t{0});
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(env.metrics.position[k].rmse, 0.05) << "axis " << k;
    EXPECT_LT(env.metrics.position[k].rmse, box.metrics.position[k].rmse) << "axis " << k;
  }
  EXPECT_LT(env.metrics.attitude_angle.rmse, 6.0);
  EXPECT_LT(env.metrics.attitude_angle.rmse, box.metrics.attitude_angle.rmse);
  EXPECT_LT(env.metrics.max_servo_rate_rad_s, env.metrics.tilt_rate_limit_rad_s);
}

// The standard vehicle: nothing saturates a rotor with either; on the fast figure eight the
// box asks the servos for more than their 3 rad/s (they slew-limit), the envelope does not.
// Tracking with the envelope is no worse than with the box.
TEST(EnvelopeFlight, StandardScenariosTrackAsWellAsTheBoxAndKeepTheServosInsideTheirLimit) {
  for (const char* scenario : {"figure8", "figure8-fast"}) {
    const SimRun box = run(scenario, "box");
    const SimRun env = run(scenario, "envelope");
    print((std::string(scenario) + ", box").c_str(), box);
    print((std::string(scenario) + ", envelope").c_str(), env);
    EXPECT_EQ(env.metrics.saturated_fraction, 0.0) << scenario;
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(env.metrics.position[k].rmse, 1.02 * box.metrics.position[k].rmse + 2e-4)
          << scenario << " axis " << k;
    EXPECT_LE(env.metrics.attitude_angle.rmse, 1.02 * box.metrics.attitude_angle.rmse + 0.01) << scenario;
    EXPECT_LT(env.metrics.max_servo_rate_rad_s, env.metrics.tilt_rate_limit_rad_s) << scenario;
  }
  const SimRun fast_box = run("figure8-fast", "box");
  EXPECT_GE(fast_box.metrics.max_servo_rate_rad_s, fast_box.metrics.tilt_rate_limit_rad_s * (1.0 - 1e-9));
}

}  // namespace
}  // namespace omav::simrun
