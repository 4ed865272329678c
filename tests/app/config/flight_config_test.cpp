// `flight:` (app/config/flight_config.hpp): every field of the shipped config reaches
// ModeParams, the NMPC bounds are passed through, and bad values name their key and range.
#include "app/config/flight_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "app/config/config_keys.hpp"
#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

std::string shipped() { return std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml"; }
std::string shipped_text() {
  std::ifstream f(shipped());
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(FlightConfig, TheShippedValuesReachModeParams) {
  WrenchBounds b;
  b.f_max_B_N = Vec3(11.0, 12.0, 13.0);
  const flight::ModeParams p = parse_flight(YamlNode::load_file(shipped()), b);
  EXPECT_DOUBLE_EQ(p.plan.margin, 0.8);
  EXPECT_DOUBLE_EQ(p.plan.rate_margin, 0.3);
  EXPECT_DOUBLE_EQ(p.plan.min_duration_s, 1.0);
  EXPECT_DOUBLE_EQ(p.plan.max_duration_s, 20.0);
  EXPECT_DOUBLE_EQ(p.failsafe_min_duration_s, 2.0);
  EXPECT_DOUBLE_EQ(p.takeoff.height_m, 1.0);
  EXPECT_DOUBLE_EQ(p.max_takeoff_height_m, 10.0);
  EXPECT_DOUBLE_EQ(p.takeoff.climb_rate_m_s, 0.5);
  EXPECT_DOUBLE_EQ(p.takeoff.accel_m_s2, 0.5);
  EXPECT_DOUBLE_EQ(p.land.descent_rate_m_s, 0.3);
  EXPECT_DOUBLE_EQ(p.land.accel_m_s2, 0.5);
  EXPECT_DOUBLE_EQ(p.touchdown.max_speed_m_s, 0.1);
  EXPECT_DOUBLE_EQ(p.touchdown.min_lag_m, 0.05);
  EXPECT_DOUBLE_EQ(p.touchdown.time_s, 0.5);
  EXPECT_DOUBLE_EQ(p.prearm.window_s, 1.0);
  EXPECT_DOUBLE_EQ(p.prearm.min_sample_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(p.prearm.max_speed_m_s, 0.1);
  EXPECT_DOUBLE_EQ(p.prearm.max_rate_rad_s, 0.1);
  EXPECT_DOUBLE_EQ(p.degraded.window_s, 1.0);
  EXPECT_DOUBLE_EQ(p.degraded.max_withheld_fraction, 0.3);
  EXPECT_EQ(p.bounds.f_max_B_N, b.f_max_B_N) << "the plan bounds are the NMPC's";
}

void expect_error(const std::string& from, const std::string& to, const std::string& key, const std::string& what) {
  std::string yaml = shipped_text();
  const std::size_t at = yaml.find(from, yaml.find("\nflight:"));
  ASSERT_NE(at, std::string::npos) << from;
  yaml.replace(at, from.size(), to);
  test::expect_config_error([](const YamlNode& n) { parse_flight(n, WrenchBounds{}); }, yaml, key, what);
}

TEST(FlightConfig, OutOfRangeValuesNameTheKeyAndTheRange) {
  expect_error("margin: 0.8", "margin: 1.5", "flight.reference.margin", "0.05");
  expect_error("rate_margin: 0.3", "rate_margin: 0", "flight.reference.rate_margin", "0.05");
  expect_error("max_duration_s: 20.0", "max_duration_s: 0.1", "flight.reference.max_duration_s", "1");
  expect_error("height_m: 1.0", "height_m: 11.0", "flight.takeoff.height_m", "10");
  expect_error("descent_rate_m_s: 0.3", "descent_rate_m_s: nan", "flight.land.descent_rate_m_s", "finite");
  expect_error("max_withheld_fraction: 0.3", "max_withheld_fraction: -0.1", "flight.degraded.max_withheld_fraction",
               "0");
  expect_error("window_s: 1.0", "window_s: 5.0", "flight.prearm.window_s", "2");
}

TEST(FlightConfig, AnUnknownKeyIsRefusedByTheSchema) {
  std::string yaml = shipped_text();
  const std::size_t at = yaml.find("  touchdown:", yaml.find("\nflight:"));
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at, "  touchdown_speed: 0.1\n");
  try {
    YamlNode::load_string(yaml, "test.yaml");
    FAIL() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "flight.touchdown_speed") << e.what();
  }
}

}  // namespace
}  // namespace omav::config
