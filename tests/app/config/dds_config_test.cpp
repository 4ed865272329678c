#include "app/config/dds_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

const char* kGood = R"(
dds:
  enabled: true
  domain_id: 7
  namespace: lab/omav_1
  world_frame_id: map
  body_frame_id: omav/base_link
  sender_clock_estimate: false
  odometry_max_age_s: 0.05
  odometry_future_tolerance_s: 0.001
  poll_rate_hz: 2000
  fifo_priority: 60
  cpu: 1
  odometry_handover: listener
  rates_hz:
    status: 5
    predicted_path: 10
    reference: 20
    wrench: 30
    disturbance: 40
    actuators: 100
)";

using test::replace;

void expect_error(const std::string& yaml, const std::string& key, const std::string& what) {
  test::expect_config_error([](const YamlNode& n) { parse_dds(n); }, yaml, key, what);
}

TEST(DdsConfig, ParsesEveryField) {
  const DdsConfig c = parse_dds(YamlNode::load_string(kGood, "test.yaml"));
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.domain_id, 7u);
  EXPECT_EQ(c.ns, "lab/omav_1");
  EXPECT_EQ(c.world_frame_id, "map");
  EXPECT_EQ(c.body_frame_id, "omav/base_link");
  EXPECT_FALSE(c.sender_clock_estimate);
  EXPECT_EQ(c.odometry_max_age_ns, 50'000'000);
  EXPECT_EQ(c.odometry_future_tolerance_ns, 1'000'000);
  EXPECT_DOUBLE_EQ(c.poll_rate_hz, 2000.0);
  EXPECT_EQ(c.fifo_priority, 60);
  EXPECT_EQ(c.cpu, 1);
  EXPECT_EQ(parse_dds(YamlNode::load_string(replace(kGood, "cpu: 1", "cpu: -1"), "test.yaml")).cpu, -1);
  EXPECT_EQ(c.odometry_handover, DdsConfig::OdometryHandover::kListener);
  EXPECT_EQ(parse_dds(YamlNode::load_string(replace(kGood, "odometry_handover: listener", "odometry_handover: io_thread"),
                                            "test.yaml"))
                .odometry_handover,
            DdsConfig::OdometryHandover::kIoThread);
  EXPECT_DOUBLE_EQ(c.rates.status, 5.0);
  EXPECT_DOUBLE_EQ(c.rates.predicted_path, 10.0);
  EXPECT_DOUBLE_EQ(c.rates.reference, 20.0);
  EXPECT_DOUBLE_EQ(c.rates.wrench, 30.0);
  EXPECT_DOUBLE_EQ(c.rates.disturbance, 40.0);
  EXPECT_DOUBLE_EQ(c.rates.actuators, 100.0);
}

TEST(DdsConfig, DomainIdIsWhereTheDdsiPortsFitIn16Bits) {
  // 7400 + 250 * 232 + 250 < 65536; 233 would not.
  expect_error(replace(kGood, "domain_id: 7", "domain_id: 233"), "dds.domain_id", "[0, 232]");
  expect_error(replace(kGood, "domain_id: 7", "domain_id: -1"), "dds.domain_id", "[0, 232]");
}

TEST(DdsConfig, NamespaceFollowsRos2NameRules) {
  for (const char* bad : {"/omav", "omav/", "1omav", "om__av", "om-av", "a//b", "\"\""})
    expect_error(replace(kGood, "namespace: lab/omav_1", std::string("namespace: ") + bad), "dds.namespace",
                 "a ROS 2 namespace");
}

TEST(DdsConfig, FramesArePrintableShortAndDifferent) {
  expect_error(replace(kGood, "world_frame_id: map", "world_frame_id: \"a b\""), "dds.world_frame_id", "frame id");
  expect_error(replace(kGood, "body_frame_id: omav/base_link", "body_frame_id: " + std::string(32, 'x')),
               "dds.body_frame_id", "1..31 printable bytes");
  expect_error(replace(kGood, "body_frame_id: omav/base_link", "body_frame_id: map"), "dds.body_frame_id",
               "a frame other than world_frame_id ('map')");
}

TEST(DdsConfig, StampLimitsAndRatesHaveTheirRanges) {
  expect_error(replace(kGood, "odometry_max_age_s: 0.05", "odometry_max_age_s: 0.001"), "dds.odometry_max_age_s",
               "[0.005, 1]");
  expect_error(replace(kGood, "odometry_future_tolerance_s: 0.001", "odometry_future_tolerance_s: -0.001"),
               "dds.odometry_future_tolerance_s", "[0, 0.1]");
  expect_error(replace(kGood, "actuators: 100", "actuators: 0"), "dds.rates_hz.actuators", "[0.1, 200]");
  expect_error(replace(kGood, "status: 5", "status: 500"), "dds.rates_hz.status", "[0.1, 200]");
  expect_error(replace(kGood, "poll_rate_hz: 2000", "poll_rate_hz: 10"), "dds.poll_rate_hz", "[100, 5000]");
  expect_error(replace(kGood, "fifo_priority: 60", "fifo_priority: 79"), "dds.fifo_priority", "[0, 78]");
  expect_error(replace(kGood, "cpu: 1", "cpu: -2"), "dds.cpu", "[-1, 1023]");
  expect_error(replace(kGood, "cpu: 1", "cpu: one"), "dds.cpu", "an integer");
  expect_error(replace(kGood, "enabled: true", "enabled: maybe"), "dds.enabled", "true or false");
  expect_error(replace(kGood, "odometry_handover: listener", "odometry_handover: callback"), "dds.odometry_handover",
               "io_thread");
}

}  // namespace
}  // namespace omav::config
