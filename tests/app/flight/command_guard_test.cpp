#include "app/flight/command_guard.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace omav::flight {
namespace {

hal::ActuatorCommand good() {
  hal::ActuatorCommand c;
  c.stamp_ns = 1;
  c.armed = true;
  c.n_units = 6;
  c.n_rotors = 12;
  for (int i = 0; i < 6; ++i) c.tilt_rad[static_cast<std::size_t>(i)] = 0.1 * i;
  for (int i = 0; i < 12; ++i) c.rotor_speed_rad_s[static_cast<std::size_t>(i)] = 400.0 + i;
  return c;
}

TEST(CommandGuard, FiniteCommandPassesAndBecomesLastGood) {
  hal::ActuatorCommand last;
  hal::ActuatorCommand c = good();
  EXPECT_TRUE(guard_command(c, last));
  EXPECT_EQ(last.rotor_speed_rad_s[11], 411.0);
}

TEST(CommandGuard, NanRotorSpeedIsReplacedByTheLastGoodCommand) {
  hal::ActuatorCommand last;
  hal::ActuatorCommand c = good();
  guard_command(c, last);
  hal::ActuatorCommand bad = good();
  bad.stamp_ns = 7;
  bad.rotor_speed_rad_s[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(guard_command(bad, last));
  EXPECT_TRUE(command_is_finite(bad));
  EXPECT_EQ(bad.rotor_speed_rad_s[3], 403.0);
  EXPECT_EQ(bad.stamp_ns, 7);
}

TEST(CommandGuard, NanWithoutAnyGoodCommandGivesZeroRotorsDisarmed) {
  hal::ActuatorCommand last;
  last.n_rotors = 1;
  last.rotor_speed_rad_s[0] = std::numeric_limits<double>::infinity();
  hal::ActuatorCommand bad = good();
  bad.tilt_rad[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(guard_command(bad, last));
  EXPECT_FALSE(bad.armed);
  EXPECT_TRUE(command_is_finite(bad));
  for (double w : bad.rotor_speed_rad_s) EXPECT_EQ(w, 0.0);
}

TEST(CommandGuard, UnusedEntriesAndBadCountsAreChecked) {
  hal::ActuatorCommand c = good();
  c.rotor_speed_rad_s[15] = std::numeric_limits<double>::quiet_NaN();  // beyond n_rotors
  EXPECT_TRUE(command_is_finite(c));
  c.n_rotors = kMaxRotors + 1;
  EXPECT_FALSE(command_is_finite(c));
  c = good();
  c.rotor_speed_rad_s[0] = -1.0;  // negative speeds are not commands
  EXPECT_FALSE(command_is_finite(c));
}

TEST(CommandGuard, ZeroCommandKeepsTiltsOfTheHoldCommand) {
  const hal::ActuatorCommand hold = good();
  const hal::ActuatorCommand z = zero_command(5, 6, 12, &hold);
  EXPECT_FALSE(z.armed);
  EXPECT_EQ(z.n_rotors, 12);
  EXPECT_DOUBLE_EQ(z.tilt_rad[5], 0.5);
  for (double w : z.rotor_speed_rad_s) EXPECT_EQ(w, 0.0);
}

}  // namespace
}  // namespace omav::flight
