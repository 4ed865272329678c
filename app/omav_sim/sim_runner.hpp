#pragma once
// Lock-step simulation of a scenario with the flight step the onboard binary runs
// (app/flight/flight_step.hpp): plant at physics_rate_hz (1 kHz), state samples at
// state_rate_hz, FlightStep::observe on each sample, control() at 100 Hz, allocate() at
// 200 Hz (failsafe machine, PD fallback and all). Arm one allocation period before t = 0,
// take off at t = 0. Faster than real time; deterministic for a given seed.
#include <optional>
#include <string>

#include "app/config/yaml_reader.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/flight/flight_messages.hpp"
#include "app/telemetry/tracking_metrics.hpp"

namespace omav::simrun {

struct SimOptions {
  std::string scenario{"figure8"};
  std::string trajectory;            // --trajectory FILE: flies the file instead of `scenario`
  std::string controller;            // empty: the best available
  bool disturbances{true};           // --disturbance default|off
  std::optional<double> duration_s;  // override the scenario's (finite, > 0)
  std::optional<std::uint64_t> seed; // override sim.seed
  double control_rate_hz{100.0};
  double allocation_rate_hz{200.0};
  double deadline_ms{10.0};
  faults::FaultPlan faults;          // --fault (app/faults/fault_plan.hpp)
};

struct SimRun {
  telemetry::RunMetrics metrics;
  telemetry::RunLog log{0};
  int n_units{0};
  int n_rotors{0};
  std::uint64_t state_samples{0};
  std::uint64_t state_rejected{0};   // withheld from the controllers (observer gate, NaN, age)
  std::uint64_t faults_injected{0};  // corrupted samples
  flight::FlightStatus status;       // the flight step's last status
};

/// Runs the scenario. Throws config::ConfigError / std::invalid_argument on bad input.
/// `loop_hook`, if given, is called once right before the timed loop starts and once right
/// after it ends (tests use it to bracket an allocation counter).
SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool begin, void* ctx) = nullptr, void* hook_ctx = nullptr);

}  // namespace omav::simrun
