// The min-power allocation (vehicle.allocation.method: min_power, docs/allocation.md) in the
// closed loop: omav_sim's lock-step simulation with actuator dynamics, noise and the default
// disturbances, flown with each method on the same seed. The null-space stage changes how
// the thrust is shared, never the wrench: tracking must stay as good, the power no higher.
#include <gtest/gtest.h>

#include "app/omav_sim/sim_runner.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

SimRun run(const std::string& scenario, const std::string& method) {
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  root.set_override("vehicle.allocation.method=" + method);
  SimOptions o;
  o.controller = "nmpc-ekf";
  o.scenario = scenario;
  o.disturbances = true;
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

}  // namespace
}  // namespace omav::simrun
