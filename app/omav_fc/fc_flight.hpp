#pragma once
// omav_fc's parts (app/omav_fc/main.cpp): the command-line options, the Flight every stage
// works on (configure → activate → run → report; everything is built by configure() at
// start-up, nothing is allocated after), the operator's status board and the run's result.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "app/config/operator_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/faults/failing_controller.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/faults/faulty_output.hpp"
#include "app/faults/sample_faults.hpp"
#include "app/omav_fc/can_bridge.hpp"
#include "app/omav_fc/dds_compose.hpp"
#include "app/omav_fc/flight_runtime.hpp"
#include "app/omav_fc/operator_link.hpp"
#include "app/omav_fc/trajectory_slot_table.hpp"
#include "app/ops/operator_server.hpp"
#include "app/ops/status_text.hpp"
#include "app/telemetry/log_writer.hpp"
#include "core/control/pd_controller.hpp"

namespace omav::fc {

struct Options {
  std::string hal{"sim"};
  std::string config_path{std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml"};
  std::string scenario{"figure8"};
  std::string trajectory;  // --trajectory FILE (instead of the scenario)
  std::string controller;
  std::string out_dir{"out/fc"};
  std::string disturbance{"default"};
  std::optional<double> duration_s;
  std::string iface;  // --hal can: CAN interface (default: config can.iface)
  int state_port{47800};
  faults::FaultPlan faults;
  bool no_rt{false};
  bool arm_auto{false};    // --arm auto: arm at once, fly the scenario (else: command mode)
  bool state_dds{false};   // --state dds: odometry over DDS is the state input
};

// The operator's `status`: published by the telemetry (main) thread, read by the operator
// server's thread; both non-real-time, so a mutex.
struct StatusBoard {
  std::mutex mu;
  ops::StatusSnapshot snap;
  std::int32_t track_slot{-1};  // the slot flown in mode track (the operator thread names it)
};

// One flight-mode change as the telemetry thread saw it (runtime.json).
struct ModeChange {
  double t_s;
  flight::Mode from, to;
  flight::ModeCause cause;
};

// Everything the flight needs, built by configure() at start-up (nothing is allocated after).
struct Flight {
  config::VehicleConfig vehicle;
  runtime::RuntimeParams rtp;
  config::Scenario scenario;
  std::string controller_name;
  double duration_s{0.0};
  flight::ControllerStack stack;
  std::unique_ptr<faults::FailingController> controller;
  std::unique_ptr<PdController> pd;
  std::unique_ptr<Allocator> allocator;
  std::unique_ptr<sim::Plant> plant;      // --hal sim only
  std::unique_ptr<fc::SimWorld> world;    // --hal sim only
  fc::CanBridge can;                      // --hal can only (outlives the runtime's threads)
  std::unique_ptr<faults::FaultyOutput> output;
  std::unique_ptr<faults::SampleFaults> sample_faults;
  std::unique_ptr<telemetry::LogRing> log;        // allocation thread → writer
  std::unique_ptr<telemetry::LogWriter> writer;   // non-RT: streams log.csv, gathers the metrics
  // Command mode only (declared before rt: the real-time threads use them until rt is gone).
  config::OperatorConfig ops_cfg;
  std::unique_ptr<fc::OperatorLink> link;           // operator thread ↔ allocation thread
  std::unique_ptr<fc::TrajectorySlotTable> slots;   // `track FILE` trajectories
  std::int32_t last_track_slot{-1};                 // operator thread: the slot last commanded
  StatusBoard board;
  std::mutex submit_mu;  // the link has one producer: the socket's thread and the DDS thread take turns
  std::unique_ptr<fc::FlightRuntime> rt;
  runtime::ProcessRtReport process;
  // Last: destroyed first (their threads call handlers that use link, slots, board, world and rt).
  fc::DdsParts dds;
  std::unique_ptr<ops::OperatorServer> server;
  bool sim() const { return world != nullptr; }
  bool command_mode() const { return link != nullptr; }
};

struct RunResult {
  bool armed{false};       // --arm auto: armed and tracking; command mode: armed at least once
  double t_arm{0.0};       // --arm auto: when armed; command mode: when commands were taken
  std::vector<ModeChange> modes;  // flight-mode changes seen (at most kMaxModeChanges)
  std::uint64_t modes_not_kept{0};
};
constexpr std::size_t kMaxModeChanges = 1024;

}  // namespace omav::fc
