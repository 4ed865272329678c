#include "app/config/runtime_config.hpp"

#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include "tests/support/config_test_util.hpp"

#include <string>

namespace omav::config {
namespace {

const char* kGood = R"(
runtime:
  nmpc_rate_hz: 100
  allocation_rate_hz: 200
  sim_rate_hz: 1000
  status_rate_hz: 1
  lock_memory: true
  threads:
    nmpc:       {fifo: true, priority: 79, cpu: 1, prefault_stack_kib: 256, phase_us: 1000}
    allocation: {fifo: true, priority: 80, cpu: 0, prefault_stack_kib: 128, phase_us: 500}
    sim:        {fifo: false, priority: 81, cpu: -1, prefault_stack_kib: 0, phase_us: 0}
  failsafe:
    stale_state_periods: 3
    nmpc_bad_cycles: 5
    actuator_error_cycles: 10
    actuator_disarm_cycles: 200
    hold_timeout_s: 1.5
    recovery_cycles: 100
)";

using test::replace;

void expect_error(const std::string& yaml, const std::string& key, const std::string& what) {
  test::expect_config_error([](const YamlNode& n) { parse_runtime(n); }, yaml, key, what);
}

TEST(RuntimeConfig, ParsesEveryField) {
  const auto p = parse_runtime(YamlNode::load_string(kGood, "test.yaml"));
  EXPECT_DOUBLE_EQ(p.nmpc_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(p.allocation_rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(p.sim_rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(p.status_rate_hz, 1.0);
  EXPECT_TRUE(p.lock_memory);
  EXPECT_EQ(p.nmpc.priority, 79);
  EXPECT_EQ(p.nmpc.cpu, 1);
  EXPECT_EQ(p.nmpc.prefault_stack_bytes, 256u * 1024u);
  EXPECT_EQ(p.allocation.prefault_stack_bytes, 128u * 1024u);
  EXPECT_FALSE(p.sim.fifo);
  EXPECT_EQ(p.sim.cpu, -1);
  EXPECT_EQ(p.nmpc.phase_ns, 1000000);
  EXPECT_EQ(p.allocation.phase_ns, 500000);
  EXPECT_EQ(p.sim.phase_ns, 0);
  EXPECT_EQ(p.failsafe.stale_state_periods, 3);
  EXPECT_EQ(p.failsafe.nmpc_bad_cycles, 5);
  EXPECT_EQ(p.failsafe.actuator_error_cycles, 10);
  EXPECT_EQ(p.failsafe.actuator_disarm_cycles, 200);
  EXPECT_DOUBLE_EQ(p.failsafe.hold_timeout_s, 1.5);
  EXPECT_EQ(p.failsafe.recovery_cycles, 100);
}

TEST(RuntimeConfig, TheProjectConfigParses) {
  const auto p = parse_runtime(YamlNode::load_file(std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml"));
  EXPECT_GT(p.allocation_rate_hz, 0.0);
}

TEST(RuntimeConfig, AnEmptyExpectedTextIsRefused) {
  EXPECT_NONFATAL_FAILURE(expect_error(replace(kGood, "priority: 79", "priority: 0"), "runtime.threads.nmpc.priority", ""),
                          "give the expected message text");
}

TEST(RuntimeConfig, MissingSectionIsAnError) {
  expect_error("vehicle: {}\n", "runtime", "a value (key is missing)");
}

TEST(RuntimeConfig, AllocationRateMustBeAnIntegerMultipleOfTheNmpcRate) {
  expect_error(replace(kGood, "allocation_rate_hz: 200", "allocation_rate_hz: 150"),
               "runtime.allocation_rate_hz", "integer multiple");
  expect_error(replace(kGood, "allocation_rate_hz: 200", "allocation_rate_hz: 50"),
               "runtime.allocation_rate_hz", "integer multiple");
}

TEST(RuntimeConfig, SimRateBelowAllocationRateIsAnError) {
  expect_error(replace(kGood, "sim_rate_hz: 1000", "sim_rate_hz: 100"), "runtime.sim_rate_hz",
               "at least allocation_rate_hz");
}

TEST(RuntimeConfig, RateOutOfRangeIsAnError) {
  expect_error(replace(kGood, "nmpc_rate_hz: 100", "nmpc_rate_hz: 0"), "runtime.nmpc_rate_hz", "a number in [1, 1000], got 0");
  expect_error(replace(kGood, "status_rate_hz: 1", "status_rate_hz: fast"), "runtime.status_rate_hz", "a finite number, got 'fast'");
}

TEST(RuntimeConfig, LockMemoryMustBeABoolean) {
  expect_error(replace(kGood, "lock_memory: true", "lock_memory: 3"), "runtime.lock_memory", "true or false, got '3'");
}

TEST(RuntimeConfig, ThreadAttributesAreValidated) {
  expect_error(replace(kGood, "priority: 79", "priority: 0"), "runtime.threads.nmpc.priority", "an integer in [1, 99], got 0");
  expect_error(replace(kGood, "priority: 80", "priority: 100"), "runtime.threads.allocation.priority", "an integer in [1, 99], got 100");
  expect_error(replace(kGood, "cpu: 1,", "cpu: -2,"), "runtime.threads.nmpc.cpu", "an integer in [-1, 1023], got -2");
  expect_error(replace(kGood, "prefault_stack_kib: 128", "prefault_stack_kib: -1"),
               "runtime.threads.allocation.prefault_stack_kib", "an integer in [0, 8192], got -1");
  expect_error(replace(kGood, "{fifo: false,", "{fifo: maybe,"), "runtime.threads.sim.fifo", "true or false, got 'maybe'");
  expect_error(replace(kGood, "    sim:        {fifo: false, priority: 81, cpu: -1, prefault_stack_kib: 0, phase_us: 0}\n", ""),
               "runtime.threads.sim", "a value (key is missing)");
  expect_error(replace(kGood, "phase_us: 500", "phase_us: 5000"), "runtime.threads.allocation.phase_us",
               "less than the thread's period");
  expect_error(replace(kGood, "phase_us: 0}", "phase_us: -1}"), "runtime.threads.sim.phase_us", "an integer in [0, 1000000], got -1");
}

TEST(RuntimeConfig, FailsafeThresholdsAreValidated) {
  expect_error(replace(kGood, "stale_state_periods: 3", "stale_state_periods: 0"),
               "runtime.failsafe.stale_state_periods", "an integer in [1, 100], got 0");
  expect_error(replace(kGood, "nmpc_bad_cycles: 5", "nmpc_bad_cycles: -1"),
               "runtime.failsafe.nmpc_bad_cycles", "an integer in [0, 1000], got -1");
  expect_error(replace(kGood, "actuator_error_cycles: 10", "actuator_error_cycles: 0"),
               "runtime.failsafe.actuator_error_cycles", "an integer in [1, 100000], got 0");
  expect_error(replace(kGood, "actuator_disarm_cycles: 200", "actuator_disarm_cycles: 5"),
               "runtime.failsafe.actuator_disarm_cycles", "at least actuator_error_cycles");
  expect_error(replace(kGood, "hold_timeout_s: 1.5", "hold_timeout_s: -1"),
               "runtime.failsafe.hold_timeout_s", "a number in [0, 60], got -1");
  expect_error(replace(kGood, "recovery_cycles: 100", "recovery_cycles: -3"),
               "runtime.failsafe.recovery_cycles", "an integer in [0, 1000000], got -3");
}


// The allocation thread's optional second stage (the HAL write after the NMPC's feedback).
TEST(RuntimeConfig, TheAllocationOutputPhaseIsOptionalAndLiesBetweenItsPhaseAndItsPeriod) {
  const auto none = parse_runtime(YamlNode::load_string(kGood, "test.yaml"));
  EXPECT_EQ(none.allocation.output_phase_ns, -1);
  EXPECT_EQ(none.allocation_output_offset_ns(), -1);
  const std::string two = replace(kGood, "phase_us: 500}", "phase_us: 500, output_phase_us: 1300}");
  const auto p = parse_runtime(YamlNode::load_string(two, "test.yaml"));
  EXPECT_EQ(p.allocation.output_phase_ns, 1300000);
  EXPECT_EQ(p.allocation_output_offset_ns(), 800000);
  expect_error(replace(two, "output_phase_us: 1300", "output_phase_us: 500"),
               "runtime.threads.allocation.output_phase_us", "greater than phase_us (500)");
  expect_error(replace(two, "output_phase_us: 1300", "output_phase_us: 5000"),
               "runtime.threads.allocation.output_phase_us", "less than the allocation period (5000");
}

}  // namespace
}  // namespace omav::config
