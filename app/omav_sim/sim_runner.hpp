#pragma once
// Lock-step simulation of a scenario with the flight step the onboard binary runs
// (app/flight/flight_step.hpp): plant at physics_rate_hz (1 kHz), state samples at
// state_rate_hz, FlightStep::observe on each sample, control() at 100 Hz, allocate() at
// 200 Hz (failsafe machine, PD fallback and all). Faster than real time; deterministic for a
// given seed.
// Scenario / --trajectory: start on the reference at rest in the air, arm one allocation
// period before t = 0, take off at t = 0 (the shell's legacy "fly the scenario").
// --mission FILE (app/ops/mission_file.hpp): start at rest on the ground (sim.ground), the
// state stream running for the pre-arm window (flight.prearm.window_s) before mission time 0;
// each command is given to the flight step's mode machine at the first allocation tick at or
// after its time (one per tick, in file order), exactly as omav_fc gets omav_ctl's. Every
// `track FILE` is loaded and checked (format, feasibility) before the run, one slot per file.
// The run ends --duration after mission time 0, or else once every command is issued and the
// vehicle is disarmed again after a flight (at most kMissionTailS after the last command).
// log.csv rows (while flying) carry the mission time.
#include <optional>
#include <string>
#include <vector>

#include "app/config/yaml_reader.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/flight/flight_messages.hpp"
#include "app/telemetry/tracking_metrics.hpp"

namespace omav::simrun {

inline constexpr double kMissionTailS = 120.0;

struct SimOptions {
  std::string scenario{"figure8"};
  std::string trajectory;            // --trajectory FILE: flies the file instead of `scenario`
  std::string mission;               // --mission FILE: plays it (no scenario)
  std::string controller;            // empty: the best available
  bool disturbances{true};           // --disturbance default|off
  std::optional<double> duration_s;  // override the scenario's (finite, > 0)
  std::optional<std::uint64_t> seed; // override sim.seed
  double control_rate_hz{100.0};
  double allocation_rate_hz{200.0};
  double deadline_ms{10.0};
  // --nmpc-cpu-deadline: the NMPC's feedback budget on the thread's CPU clock, as omav_fc
  // runs it (results then depend on the host's load). Default: no clock, deterministic.
  bool nmpc_cpu_deadline{false};
  faults::FaultPlan faults;          // --fault (app/faults/fault_plan.hpp)
};

/// What happened during a mission, in order (fixed capacity, formatted after the run).
struct MissionEvent {
  double t_s{0.0};                   // mission time
  bool is_command{false};            // a command and its reply; else a mode change
  int line{0};                       // the command's line in the mission file
  flight::OperatorCommand command;
  flight::CommandReply reply;
  flight::Mode mode{flight::Mode::kDisarmed};
  flight::ModeCause cause{flight::ModeCause::kNone};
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
  std::vector<MissionEvent> events;  // --mission: commands, replies and mode changes
  std::uint64_t events_dropped{0};   // beyond the events' capacity
};

/// Runs the scenario. Throws config::ConfigError / std::invalid_argument on bad input.
/// `loop_hook`, if given, is called once right before the timed loop starts and once right
/// after it ends (tests use it to bracket an allocation counter).
SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool begin, void* ctx) = nullptr, void* hook_ctx = nullptr);

}  // namespace omav::simrun
