// The min-power allocation (vehicle.allocation.method: min_power, docs/allocation.md) in the
// closed loop: omav_sim's lock-step simulation with actuator dynamics, noise and the default
// disturbances, flown with each method on the same seed. The null-space stage changes how
// the thrust is shared, never the wrench: tracking must stay as good, the power no higher.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "app/omav_sim/sim_runner.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

SimRun run(const std::string& scenario, const std::string& method, bool disturbances = true,
           const std::vector<std::string>& overrides = {}) {
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  root.set_override("vehicle.allocation.method=" + method);
  for (const auto& s : overrides) root.set_override(s);
  SimOptions o;
  o.controller = "nmpc-ekf";
  o.scenario = scenario;
  o.disturbances = disturbances;
  return run_simulation(root, o);
}

TEST(MinPowerFlight, TracksAsThePseudoInverseDoesWithNoMorePower) {
  for (const char* scenario : {"figure8", "figure8-fast"}) {
    const SimRun pinv = run(scenario, "pseudo_inverse");
    const SimRun mp = run(scenario, "min_power");
    ASSERT_EQ(mp.metrics.samples, pinv.metrics.samples) << scenario;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(mp.metrics.position[k].rmse, 1.05 * pinv.metrics.position[k].rmse + 2e-4) << scenario << " axis " << k;
      EXPECT_LE(mp.metrics.attitude[k].rmse, 1.05 * pinv.metrics.attitude[k].rmse + 0.01) << scenario << " axis " << k;
    }
    EXPECT_LE(mp.metrics.mean_rotor_power_W, pinv.metrics.mean_rotor_power_W * (1.0 + 1e-4)) << scenario;
    EXPECT_GT(mp.metrics.mean_rotor_power_W, 0.9 * pinv.metrics.mean_rotor_power_W) << scenario;
    EXPECT_LE(mp.metrics.saturated_fraction, pinv.metrics.saturated_fraction) << scenario;
    EXPECT_LE(mp.metrics.max_servo_rate_rad_s, mp.metrics.tilt_rate_limit_rad_s * (1.0 + 1e-9)) << scenario;
    std::printf("%s: mean shaft power %.2f W (pseudo-inverse) vs %.2f W (min-power); x RMSE %.2f vs %.2f mm\n",
                scenario, pinv.metrics.mean_rotor_power_W, mp.metrics.mean_rotor_power_W,
                1e3 * pinv.metrics.position[0].rmse, 1e3 * mp.metrics.position[0].rmse);
  }
}

TEST(MinPowerFlight, FliesThePitchFlipAndHover90WhereThePseudoInverseLosesTheVehicle) {
  // At 90° of pitch the x-arm units can only push across the body x axis, and the
  // pseudo-inverse unloads them: their tilt is undefined, jumps, and the vehicle is lost. The
  // min-power stage's thrust floor keeps them loaded through the null space. Both with the
  // lateral force box widened to carry the weight along body x (docs/steep-attitude.md).
  const std::string box = "vehicle.wrench_limits.force_N=[60.0, 60.0, 90.0]";
  struct Case {
    const char* scenario;
    bool disturbances;
    std::vector<std::string> overrides;
  };
  const Case cases[] = {{"flip", true, {box, "scenarios.flip.axis_B=[0.0, 1.0, 0.0]"}},  // about body y
                        {"hover-90", false, {box}}};
  for (const Case& c : cases) {
    const SimRun pinv = run(c.scenario, "pseudo_inverse", c.disturbances, c.overrides);
    const SimRun mp = run(c.scenario, "min_power", c.disturbances, c.overrides);
    std::printf("%s: geodesic attitude RMSE %.2f deg (pseudo-inverse) vs %.2f deg (min-power); x RMSE %.1f vs %.1f mm\n",
                c.scenario, pinv.metrics.attitude_angle.rmse, mp.metrics.attitude_angle.rmse,
                1e3 * pinv.metrics.position[0].rmse, 1e3 * mp.metrics.position[0].rmse);
    EXPECT_GT(pinv.metrics.attitude_angle.rmse, 20.0) << c.scenario << ": the pseudo-inverse was expected to lose it";
    EXPECT_LT(mp.metrics.attitude_angle.rmse, 2.0) << c.scenario;
    for (int k = 0; k < 3; ++k) EXPECT_LT(mp.metrics.position[k].rmse, 0.03) << c.scenario << " axis " << k;
    EXPECT_EQ(mp.metrics.saturated_fraction, 0.0) << c.scenario;
  }
}

}  // namespace
}  // namespace omav::simrun
