// hal/time_base.hpp: the one place that converts monotonic ↔ runtime ↔ flight time. Values by
// hand; the extremes must saturate, never wrap (issue 15: a forged INT64_MIN stamp minus t0
// used to overflow into the far future).
#include "hal/time_base.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace omav::hal {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

TEST(TimeBase, ConvertsBothWaysAroundT0) {
  TimeBase tb;
  EXPECT_FALSE(tb.valid());
  tb.t0_mono_ns = 5'000'000'000;
  EXPECT_TRUE(tb.valid());
  EXPECT_EQ(tb.runtime_from_monotonic(5'000'000'123), 123);
  EXPECT_EQ(tb.runtime_from_monotonic(4'000'000'000), -1'000'000'000);
  EXPECT_EQ(tb.monotonic_from_runtime(-1'000'000'000), 4'000'000'000);
  EXPECT_DOUBLE_EQ(flight_time_s(7'500'000'000, 5'000'000'000), 2.5);
  EXPECT_DOUBLE_EQ(flight_time_s(4'000'000'000, 5'000'000'000), -1.0);
}

TEST(TimeBase, ExtremeStampsSaturateInsteadOfWrapping) {
  TimeBase tb;
  tb.t0_mono_ns = 2'000'000'000;
  EXPECT_EQ(tb.runtime_from_monotonic(kMin), kMin);  // far past stays far past
  EXPECT_EQ(tb.runtime_from_monotonic(kMax), kMax - 2'000'000'000);
  EXPECT_EQ(tb.monotonic_from_runtime(kMax), kMax);
  EXPECT_EQ(saturating_sub(kMin, 1), kMin);
  EXPECT_EQ(saturating_sub(kMax, -1), kMax);
  EXPECT_EQ(saturating_sub(0, kMin), kMax);
  EXPECT_EQ(saturating_add(kMax, 1), kMax);
  EXPECT_EQ(saturating_add(kMin, -1), kMin);
  EXPECT_LT(flight_time_s(kMin, 1'000'000'000), -9e9);
  EXPECT_GT(flight_time_s(kMax, -1'000'000'000), 9e9);
}

}  // namespace
}  // namespace omav::hal
