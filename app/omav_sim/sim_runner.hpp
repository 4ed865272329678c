#pragma once
// Lock-step simulation of a scenario with exactly the flight code the onboard binary runs:
// plant at physics_rate_hz (1 kHz), state samples at state_rate_hz, the control step at
// 100 Hz, the allocation step at 200 Hz holding the latest wrench trajectory. Faster than
// real time; deterministic for a given seed.
#include <optional>
#include <string>
#include <vector>

#include "app/config/yaml_reader.hpp"
#include "app/telemetry/tracking_metrics.hpp"

namespace omav::simrun {

/// A corrupted state sample injected at the first state sample at or after t_s (tests and
/// `omav_sim --fault`): the EKF must reject it and the vehicle keep tracking.
struct StateFault {
  enum class Kind { kNaN, kPositionJump, kAttitudeJump } kind{Kind::kNaN};
  double t_s{0.0};
  double magnitude{0.0};  // m for position jumps (along x_W), deg for attitude jumps (about x_B)
};

struct SimOptions {
  std::string scenario{"figure8"};
  std::string controller;            // empty: the best available
  bool disturbances{true};           // --disturbance default|off
  std::optional<double> duration_s;  // override the scenario's
  std::optional<std::uint64_t> seed; // override sim.seed
  double control_rate_hz{100.0};
  double allocation_rate_hz{200.0};
  double deadline_ms{10.0};
  std::vector<StateFault> faults;
};

struct SimRun {
  telemetry::RunMetrics metrics;
  telemetry::RunLog log{0};
  int n_units{0};
  int n_rotors{0};
  std::uint64_t state_samples{0};
  std::uint64_t state_rejected{0};   // withheld from the controller by the observer's gate
  std::uint64_t faults_injected{0};
};

/// Parses "nan@T", "jump@T:METRES", "attitude@T:DEGREES" (the --fault flag).
StateFault parse_fault(const std::string& spec);

/// Runs the scenario. Throws config::ConfigError / std::invalid_argument on bad input.
/// `loop_hook`, if given, is called once right before the timed loop starts and once right
/// after it ends (tests use it to bracket an allocation counter).
SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool begin, void* ctx) = nullptr, void* hook_ctx = nullptr);

}  // namespace omav::simrun
