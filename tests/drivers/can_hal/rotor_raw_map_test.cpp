// The rotor speed <-> RawCommand map shared by CanActuatorOutput and can_plant_emulator,
// against values derived by hand from the formula in rotor_raw_map.hpp.
#include "drivers/can_hal/rotor_raw_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace omav::drivers::can_hal {
namespace {

CanActuatorParams params() {
  CanActuatorParams p;
  p.speed_min_rad_s = 100.0;
  p.speed_max_rad_s = 1100.0;
  p.raw_min = 1000;
  p.raw_max = 8000;
  return p;
}

TEST(RotorRawMap, MapsSpeedLinearlyBetweenTheEndpointsAndClamps) {
  const CanActuatorParams p = params();
  EXPECT_EQ(raw_for_speed(p, 600.0), 4500);    // x = 0.5: 1000 + 0.5·7000
  EXPECT_EQ(raw_for_speed(p, 100.0), 1000);    // ω_min -> raw_min
  EXPECT_EQ(raw_for_speed(p, 1100.0), 8000);   // ω_max -> raw_max
  EXPECT_EQ(raw_for_speed(p, 100.1), 1001);    // 1000 + 0.7 rounds to 1001
  EXPECT_EQ(raw_for_speed(p, 50.0), 1000);     // below ω_min but spinning: clamped to raw_min
  EXPECT_EQ(raw_for_speed(p, 5000.0), 8000);   // above ω_max: clamped
  EXPECT_EQ(raw_for_speed(p, 0.0), 0);         // stopped
  EXPECT_EQ(raw_for_speed(p, -10.0), 0);
  EXPECT_EQ(raw_for_speed(p, std::numeric_limits<double>::quiet_NaN()), 0);
}

TEST(RotorRawMap, InverseGivesTheSpeedOfARawCommand) {
  const CanActuatorParams p = params();
  EXPECT_DOUBLE_EQ(speed_for_raw(p, 4500), 600.0);
  EXPECT_DOUBLE_EQ(speed_for_raw(p, 8000), 1100.0);
  EXPECT_DOUBLE_EQ(speed_for_raw(p, 1000), 100.0);
  EXPECT_DOUBLE_EQ(speed_for_raw(p, 0), 0.0);
  // Round trip within half a raw step (1000/7000 rad/s per step).
  for (double w = 100.0; w <= 1100.0; w += 7.3)
    EXPECT_NEAR(speed_for_raw(p, raw_for_speed(p, w)), w, 0.5 * 1000.0 / 7000.0 + 1e-12) << w;
}

}  // namespace
}  // namespace omav::drivers::can_hal
