// omav_fc — the onboard flight controller binary.
//   omav_fc --hal sim|can [--config FILE] [--arm auto|operator] [--scenario NAME | --trajectory FILE]
//           [--controller NAME] [--duration S] [--out DIR] [--disturbance default|off]
//           [--fault KIND@T ...] [--no-rt] [--iface IF] [--state-port N] [--state hal|dds]
// ROS 2 over DDS (issue 13, docs/ros2-wire.md): config `dds.enabled` (or --state dds) starts the
// DDS node (app/omav_fc/dds_node.hpp: commands in, status and outputs out); `--state dds` also
// takes odometry as the state input, and with --hal sim publishes the simulated vehicle's
// state as that odometry (app/omav_fc/dds_mocap.hpp), so the loop's state path is DDS.
// Command mode (the default, `--arm operator`; issue 12, docs/operator-protocol.md): the
// operator server (config `operator:`) is started in configure(), before the vehicle can arm;
// omav_fc waits for `arm`, then flies what omav_ctl commands (takeoff, hold, goto, track FILE,
// land, kill) until SIGINT/SIGTERM; --duration S is then an optional maximum run time. With
// --hal sim the simulated vehicle starts on the ground at rest (sim.ground).
// `--arm auto` (benches, tests): today's behaviour: arm as soon as possible, fly the scenario
// (or --trajectory FILE: read and validated, format and dynamic feasibility, in configure();
// a bad file is an error naming file, line and reason, exit 2) for --duration, starting in the
// air on its first point; no operator socket.
// configure (parse, allocate, validate, operator server) → activate (threads up, disarmed) →
// run (arm / wait for the operator; telemetry) → report (disarm, write outputs). The flight
// itself is app/flight/flight_step.hpp, the same step omav_sim runs; this binary adds threads,
// clocks and I/O.
// Writes DIR/log.csv and DIR/metrics.json (same columns as omav_sim), DIR/health.csv (one row
// per status period) and DIR/runtime.json (per-thread timing, heap/lock monitor, failsafe).
// Memory is fixed for any --duration: log.csv and health.csv are streamed during the flight
// (log.csv by a non-real-time writer thread draining a 2 s ring, app/telemetry/log_writer.hpp),
// metrics.json is computed after the flight from a scratch file of the error series.
// SIGINT/SIGTERM: orderly disarm (zero rotor commands), outputs written, exit 0.
// Operator commands reach the allocation thread through app/omav_fc/operator_link.hpp (two
// lock-free rings); `track FILE` is loaded and validated here, in the operator thread, into a
// free pre-allocated trajectory slot (app/omav_fc/trajectory_slot_table.hpp); `status` reads a
// snapshot the telemetry (main) thread publishes under a mutex (both threads non-real-time).
#include <CLI/CLI.hpp>

#include <sched.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "app/config/flight_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/operator_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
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
#include "app/omav_fc/report.hpp"
#include "app/omav_fc/trajectory_slot_table.hpp"
#include "app/ops/operator_server.hpp"
#include "app/ops/status_text.hpp"
#include "app/runtime/heap_hook.hpp"
#include "app/runtime/signals.hpp"
#include "app/telemetry/log_writer.hpp"
#include "app/telemetry/tracking_metrics.hpp"
#include "app/trajectory/trajectory_file.hpp"
#include "app/trajectory/trajectory_scenario.hpp"
#include "core/control/pd_controller.hpp"
#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/state_on_reference.hpp"

using namespace omav;

namespace {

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

// health.csv, streamed by the telemetry (main) thread: one row per status period, flushed
// as written; the first failure is reported and the rest of the rows skipped (counted).
struct HealthCsv {
  std::FILE* f{nullptr};
  std::string path, error;
  std::uint64_t rows{0}, rows_not_written{0};
  void open(const std::string& p) {
    path = p;
    f = std::fopen(p.c_str(), "w");
    if (f == nullptr) error = std::strerror(errno);
    else write(fc::health_csv_header());
    rows = 0;
  }
  void write(const std::string& row) {
    if (f == nullptr || !error.empty()) {
      ++rows_not_written;
      return;
    }
    if (std::fprintf(f, "%s\n", row.c_str()) < 0 || std::fflush(f) != 0) {
      error = std::strerror(errno);
      ++rows_not_written;
      return;
    }
    ++rows;
  }
  bool close() {  // true if every row was written
    if (f != nullptr && std::fclose(f) != 0 && error.empty()) error = std::strerror(errno);
    f = nullptr;
    return error.empty();
  }
};

struct RunResult {
  bool armed{false};       // --arm auto: armed and tracking; command mode: armed at least once
  double t_arm{0.0};       // --arm auto: when armed; command mode: when commands were taken
  std::vector<ModeChange> modes;  // flight-mode changes seen (at most kMaxModeChanges)
  std::uint64_t modes_not_kept{0};
};
constexpr std::size_t kMaxModeChanges = 1024;

// --self-test-monitors: proves the heap and lock hooks see a monitored thread's allocations
// and lock acquisitions (so a zero in a flight run means something).
int self_test_monitors() {
  runtime::RtThreadSlot slot;
  slot.name = "probe";
  runtime::rt_monitor::arm();
  std::thread t([&] {
    runtime::rt_monitor::attach_this_thread(&slot);
    auto* v = new std::vector<int>(10);
    delete v;
    runtime::heap_hook::probe_c_allocation();  // malloc + free: counted as c_allocations
    static std::mutex mu;
    { std::lock_guard<std::mutex> g(mu); }
    runtime::rt_monitor::attach_this_thread(nullptr);
  });
  t.join();
  runtime::rt_monitor::disarm();
  nlohmann::json j{{"hooks_installed", runtime::rt_monitor::hooks_installed()},
                   {"allocations", slot.allocations.load()},
                   {"c_allocations", slot.c_allocations.load()},
                   {"locks", slot.lock_calls.load()}};
  std::cout << j.dump() << "\n";
  return 0;
}

// ---- operator handlers (the operator server's thread: SCHED_OTHER, may allocate) -----------
// A command: `track FILE` is loaded and validated here into a free slot; then the command goes
// through the link to the allocation thread, whose reply comes back (or `unavailable`).
flight::CommandReply command_handler(Flight& f, const flight::OperatorCommand& c) {
  std::lock_guard<std::mutex> serial(f.submit_mu);
  flight::OperatorCommand cmd = c;
  if (cmd.verb == flight::OperatorVerb::kTrack) {
    const fc::TrajectorySlotTable::Loaded ld = f.slots->load(cmd.track_file, f.rt->slots_in_use(), f.last_track_slot);
    if (ld.slot < 0) {
      std::fprintf(stderr, "[omav_fc] track %s refused: %s\n", cmd.track_file, ld.error.c_str());
      flight::CommandReply r;
      r.refusal = flight::CommandRefusal::kBadArgument;
      std::snprintf(r.detail, sizeof r.detail, "%s", ld.error.c_str());  // the file's own text (cut to fit)
      return r;
    }
    cmd.track_slot = ld.slot;
    f.last_track_slot = ld.slot;
  }
  return f.link->submit(cmd);
}

// A trajectory from command/trajectory (the DDS command thread): into a free slot, then track.
flight::CommandReply track_samples_handler(Flight& f, const std::string& name, const TrajectorySample* samples,
                                           std::size_t n, SampleColumns columns, std::int64_t t0_ns) {
  if (!f.command_mode()) throw fc::OperatorUnavailable("no operator commands with --arm auto");
  std::lock_guard<std::mutex> serial(f.submit_mu);
  const fc::TrajectorySlotTable::Loaded ld =
      f.slots->load_samples(name, samples, n, columns, f.rt->slots_in_use(), f.last_track_slot);
  flight::CommandReply r;
  if (ld.slot < 0) {
    r.refusal = flight::CommandRefusal::kBadArgument;
    std::snprintf(r.detail, sizeof r.detail, "%s", ld.error.c_str());
    return r;
  }
  flight::OperatorCommand cmd;
  cmd.verb = flight::OperatorVerb::kTrack;
  cmd.id = 0x7fffff00u + static_cast<std::uint32_t>(ld.slot);
  std::snprintf(cmd.track_file, sizeof cmd.track_file, "%s", name.c_str());
  cmd.track_slot = ld.slot;
  cmd.track_t0_ns = t0_ns;
  f.last_track_slot = ld.slot;
  return f.link->submit(cmd);
}

ops::StatusSnapshot status_snapshot(Flight& f) {
  ops::StatusSnapshot s;
  std::int32_t slot = -1;
  {
    std::lock_guard<std::mutex> g(f.board.mu);
    s = f.board.snap;
    slot = f.board.track_slot;
  }
  if (slot >= 0 && f.slots) std::snprintf(s.track_file, sizeof s.track_file, "%s", f.slots->file(slot).c_str());
  return s;
}

std::string status_handler(Flight& f) { return ops::status_text(status_snapshot(f)); }

template <std::size_t N>
void copy_name(char (&dst)[N], const char* src) {
  std::snprintf(dst, N, "%s", src);
}

// The telemetry thread's snapshot of the flight for `status`.
void publish_status(Flight& f, const flight::FlightStatus& st, double t_s) {
  const flight::AllocationStatus& a = st.alloc;
  const fc::OpsView& v = f.rt->ops_view();
  ops::StatusSnapshot s;
  s.t_s = t_s;
  copy_name(s.mode, flight::to_string(a.flight_mode));
  s.armed = a.mode != flight::FlightMode::kDisarmed;
  s.state_valid = v.has_state && (a.prearm_failures & flight::kPrearmNoState) == 0;
  if (v.has_state) {
    s.state_age_s = hal::ns_to_s(hal::saturating_sub(v.now_ns, v.stamp_ns));
    s.p_W_m = v.p_W_m;
    s.q_WB = v.q_WB;
  }
  s.p_ref_W_m = v.p_ref_W_m;
  copy_name(s.controller, flight::to_string(a.source));
  copy_name(s.failsafe, a.mode == flight::FlightMode::kFailsafe ? flight::to_string(a.reason) : "none");
  s.prearm_failures = a.prearm_failures;
  s.commands_accepted = a.commands_accepted;
  s.commands_refused = a.commands_refused;
  std::lock_guard<std::mutex> g(f.board.mu);
  f.board.snap = s;
  f.board.track_slot = a.flight_mode == flight::Mode::kTrack ? v.ref_slot : -1;
}

// ---- configure: parse, allocate, validate ---------------------------------------------------
// Returns 0, or the exit code of a refusal (its message printed).
int configure(const Options& o, Flight& f) {
  const auto root = config::YamlNode::load_file(o.config_path);
  f.vehicle = config::parse_vehicle(root);
  f.rtp = config::parse_runtime(root);
  if (o.no_rt) {
    f.rtp.lock_memory = false;
    for (auto* t : {&f.rtp.nmpc, &f.rtp.allocation, &f.rtp.sim}) {
      t->fifo = false;
      t->cpu = -1;
    }
  }
  if (o.arm_auto) {
    f.scenario = o.trajectory.empty() ? config::parse_scenario(root, o.scenario)
                                       : trajectory::load_trajectory_scenario(root, o.trajectory);
  } else {
    f.scenario.name = "operator";  // what is flown comes from the operator's commands
    f.scenario.duration_s = 0.0;
  }
  if (!o.trajectory.empty()) {
    const std::string note = trajectory::moving_end_note(f.scenario);
    if (!note.empty()) std::cerr << "omav_fc: note: " << note << "\n";
  }
  f.duration_s = o.duration_s ? *o.duration_s : o.arm_auto ? f.scenario.duration_s : 0.0;  // 0: until a signal
  f.controller_name = o.controller.empty() ? flight::default_controller_name() : o.controller;
  f.stack = flight::make_controller(f.controller_name, flight::ControllerContext{root, f.vehicle});
  f.controller = std::make_unique<faults::FailingController>(*f.stack.controller, o.faults.nmpc_fail_at_s);
  f.pd = std::make_unique<PdController>(f.vehicle.body, config::parse_pd(root), f.vehicle.limits);
  AllocationParams alloc_params = f.vehicle.allocation;
  alloc_params.min_power.period_s = 1.0 / f.rtp.allocation_rate_hz;
  f.allocator = std::make_unique<Allocator>(f.vehicle.geometry, alloc_params);
  f.sample_faults = std::make_unique<faults::SampleFaults>(o.faults);

  fc::FlightSetup setup;
  setup.rt = f.rtp;
  setup.step.control_period_s = 1.0 / f.rtp.nmpc_rate_hz;
  setup.step.allocation_period_s = 1.0 / f.rtp.allocation_rate_hz;
  setup.step.failsafe = f.rtp.failsafe;
  setup.step.model = f.vehicle.body;
  const nmpc::NmpcParams nmpc_bounds = config::parse_nmpc(root, f.vehicle.limits);
  setup.step.modes = config::parse_flight(root, nmpc::reference_bounds(nmpc_bounds));
  if (!o.arm_auto) {
    f.ops_cfg = config::parse_operator(root);
    f.link = std::make_unique<fc::OperatorLink>(runtime::monotonic_clock());
    f.slots = std::make_unique<fc::TrajectorySlotTable>(f.ops_cfg.trajectory_slots, f.vehicle.body, nmpc_bounds);
    setup.link = f.link.get();
    setup.parts.slots = &f.slots->slots();
  }
  hal::ActuatorOutput* hal_out = nullptr;
  if (o.hal == "sim") {
    sim::PlantParams pp = config::parse_sim(root, f.vehicle, o.disturbance == "default");
    pp.ground.enabled = !o.arm_auto;  // command mode: waiting for `arm` on the ground
    f.plant = std::make_unique<sim::Plant>(pp);
    if (o.arm_auto)
      f.plant->reset(state_on_reference(f.scenario.reference->evaluate(0.0)));  // in the air, on the scenario
    else
      f.plant->reset_disarmed(sim::ground_start_state(pp.ground));  // landed, rotors stopped
    f.world = std::make_unique<fc::SimWorld>(*f.plant, pp.state_rate_hz, o.faults);
    if (!o.arm_auto) f.world->run_from_start();  // the ground holds it: not frozen
    setup.step.takeoff_grid_ns = f.world->state_period_ns();
    setup.sim = f.world.get();
    setup.state_input = &f.world->state_input();
    hal_out = &f.world->actuator_output();
  } else {
    if (o.faults.cpu_freeze_at_s >= 0.0) {
      std::cerr << "omav_fc: --fault cpu-freeze needs --hal sim (it holds the simulated world's CPU)\n";
      return 2;
    }
    std::string err, warn;
    if (!f.can.open(config::parse_can(root), o.iface, static_cast<std::uint16_t>(o.state_port), &err, &warn)) {
      std::cerr << "omav_fc: " << err << "\n";
      return 1;
    }
    if (!warn.empty()) std::cerr << "omav_fc: " << warn << "\n";
    setup.state_input = &f.can.state_input();
    hal_out = &f.can.actuator_output();
  }
  {  // ROS 2 over DDS (dds_compose.hpp): the node, and with --state dds the state input.
    fc::DdsHooksFor h;
    h.command = [&f](const flight::OperatorCommand& c) {
      if (!f.command_mode()) throw fc::OperatorUnavailable("no operator commands with --arm auto");
      return command_handler(f, c);
    };
    h.track = [&f](const std::string& name, const TrajectorySample* p, std::size_t n, SampleColumns c,
                   std::int64_t t0) { return track_samples_handler(f, name, p, n, c, t0); };
    h.status = [&f] { return status_snapshot(f); };
    h.output_view = [&f](fc::OutputView& v) { return f.rt->read_output_view(v); };
    h.horizon = [&f](fc::HorizonView& v) { return f.rt->read_horizon(v); };
    std::string err;
    if (!fc::compose_dds(root, o.state_dds, f.world ? &f.world->state_input() : nullptr,
                         f.world ? f.world->state_period_ns() : 0, o.faults, o.no_rt, std::move(h),
                         f.dds, &err)) {
      std::cerr << "omav_fc: " << err << "\n";
      return 2;
    }
    if (o.state_dds) setup.state_input = f.dds.state_input();
    // predicted_path: the NMPC's horizon (another controller has none to show).
    if (f.dds.active()) setup.horizon_source = dynamic_cast<const nmpc::NmpcController*>(f.stack.controller.get());
  }
  f.output = std::make_unique<faults::FaultyOutput>(*hal_out, o.faults.actuator_error_at_s);
  setup.parts.controller = f.controller.get();
  setup.parts.observer = f.stack.observer.get();
  setup.parts.pd = f.pd.get();
  setup.parts.allocator = f.allocator.get();
  setup.parts.reference = f.scenario.reference.get();
  setup.parts.output = f.output.get();
  setup.sample_faults = f.sample_faults.get();
  setup.faulty_output = f.output.get();
  // Fixed size whatever the duration (telemetry::kLogRingSeconds of samples).
  f.log = std::make_unique<telemetry::LogRing>(telemetry::log_ring_rows(f.rtp.allocation_rate_hz));
  f.writer = std::make_unique<telemetry::LogWriter>(*f.log, f.vehicle.geometry.n_units, f.vehicle.geometry.n_rotors());
  setup.log = f.log.get();
  f.rt = std::make_unique<fc::FlightRuntime>(setup);
  if (!f.sim()) f.can.bind(f.rt->time_base());
  if (f.command_mode()) {
    // Before the vehicle can arm: commands reach the flight step only once run() has armed
    // the heap/lock monitor (until then the link answers `unavailable`).
    f.server = std::make_unique<ops::OperatorServer>();
    f.server->set_command_handler([&f](const flight::OperatorCommand& c) { return command_handler(f, c); });
    f.server->set_status_handler([&f] { return status_handler(f); });
    f.server->set_log([](const std::string& line) { std::fprintf(stderr, "[omav_fc] %s\n", line.c_str()); });
    std::string err;
    if (!f.server->start(f.ops_cfg.server, &err)) {
      std::cerr << "omav_fc: operator socket: " << err << "\n";
      return 2;
    }
  }
  return 0;
}

// ---- activate: threads up, RT attributes applied, loops running disarmed --------------------
void activate(const Options& o, Flight& f, HealthCsv& health) {
  if (!runtime::install_shutdown_handlers()) std::cerr << "omav_fc: warning: no signal handlers\n";
  // The outputs are streamed during the flight: the directory first (a failure is reported
  // here and again with each file; the vehicle flies regardless).
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) std::cerr << "omav_fc: cannot create " << o.out_dir << ": " << ec.message() << "\n";
  // Started before the RT threads, from this SCHED_OTHER unpinned thread; it sets
  // SCHED_OTHER itself and is never attached to the heap/lock monitor.
  f.writer->start(o.out_dir + "/log.csv", o.out_dir + "/.metrics_series.tmp");
  if (!f.writer->stats().error.empty()) std::cerr << "omav_fc: " << f.writer->stats().error << " (flying without a log)\n";
  health.open(o.out_dir + "/health.csv");
  if (!health.error.empty())
    std::cerr << "omav_fc: cannot write " << health.path << ": " << health.error << "\n";
  f.process = runtime::setup_process(f.rtp.lock_memory);
  if (!f.process.warning.empty()) std::cerr << "omav_fc: " << f.process.warning << "\n";
  f.rt->start(0.2);
  fc::start_dds(f.dds, *f.rt);  // after start(): the time base is set
  for (const fc::ThreadInfo* ti : {&f.rt->alloc, &f.rt->nmpc, &f.rt->simt}) {
    if (ti == &f.rt->simt && !f.sim()) continue;
    const auto& r = ti->rt_report;
    if (!r.warning.empty()) std::cerr << "omav_fc: " << r.warning << "\n";
    std::printf("[omav_fc] thread %-5s period %6.0f us  %s prio %d  cpu %d  stack %zu KiB\n", ti->health.name,
                static_cast<double>(ti->health.period_ns) * 1e-3, r.fifo_active ? "SCHED_FIFO" : "SCHED_OTHER",
                r.priority, r.cpu, r.stack_prefaulted_bytes / 1024);
  }
  if (f.command_mode())
    std::printf("[omav_fc] hal %s, command mode (socket %s), controller %s, %s, memory %s\n", o.hal.c_str(),
                f.ops_cfg.server.socket_path.c_str(), f.controller_name.c_str(),
                f.duration_s > 0.0 ? ("at most " + std::to_string(f.duration_s) + " s").c_str() : "until SIGINT/SIGTERM",
                f.process.memory_locked ? "locked" : "NOT locked");
  else
    std::printf("[omav_fc] hal %s, scenario %s, controller %s, %.1f s, memory %s\n", o.hal.c_str(),
                f.scenario.name.c_str(), f.controller_name.c_str(), f.duration_s,
                f.process.memory_locked ? "locked" : "NOT locked");
  std::fflush(stdout);
}

// ---- run: arm, then this thread is the non-real-time telemetry thread -----------------------
RunResult run(Flight& f, HealthCsv& health) {
  RunResult r;
  r.modes.reserve(kMaxModeChanges);
  fc::FlightRuntime& rt = *f.rt;
  const bool cmd_mode = f.command_mode();
  if (cmd_mode) {
    rt.arm_monitor();              // from here on the RT threads must not allocate or lock
    f.link->set_accepting(true);   // ... and operator commands reach the flight step
    r.t_arm = rt.now_s();
    std::printf("[omav_fc] waiting for operator commands on %s at t=%.3f s\n", f.ops_cfg.server.socket_path.c_str(),
                r.t_arm);
  } else {
    r.armed = rt.arm(2.0);
    if (!r.armed) std::cerr << "omav_fc: arming refused (no valid state?)\n";
    r.t_arm = rt.now_s();
    std::printf("[omav_fc] armed and tracking at t=%.3f s\n", r.t_arm);
  }
  std::fflush(stdout);

  const double status_period = 1.0 / f.rtp.status_rate_hz;
  double next_status = r.t_arm + status_period;
  flight::FlightMode last_mode = rt.status().alloc.mode;
  flight::Mode last_flight_mode = rt.status().alloc.flight_mode;
  while (r.armed || cmd_mode) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double t = rt.now_s();
    const flight::FlightStatus& st = rt.status();
    if (cmd_mode || f.dds.active()) publish_status(f, st, t);
    if (st.alloc.mode != last_mode) {
      std::printf("[omav_fc] t=%.3f s mode %s -> %s (reason %s)\n", t, flight::to_string(last_mode),
                  flight::to_string(st.alloc.mode), flight::to_string(st.alloc.reason));
      last_mode = st.alloc.mode;
      if (cmd_mode && last_mode != flight::FlightMode::kDisarmed) r.armed = true;
    }
    if (st.alloc.flight_mode != last_flight_mode) {
      std::printf("[omav_fc] t=%.3f s flight mode %s -> %s (cause %s)\n", t, flight::to_string(last_flight_mode),
                  flight::to_string(st.alloc.flight_mode), flight::to_string(st.alloc.mode_cause));
      if (r.modes.size() < kMaxModeChanges)
        r.modes.push_back({t, last_flight_mode, st.alloc.flight_mode, st.alloc.mode_cause});
      else
        ++r.modes_not_kept;
      last_flight_mode = st.alloc.flight_mode;
    }
    if (t >= next_status) {
      std::printf("%s\n", fc::status_line(rt, st, t).c_str());
      health.write(fc::health_csv_row(rt, st, t));
      if (!f.sim()) std::printf("%s\n", f.can.status_line(runtime::monotonic_ns()).c_str());
      std::fflush(stdout);
      next_status += status_period;
    }
    if (runtime::shutdown_requested()) {
      std::printf("[omav_fc] signal %d: orderly disarm, zero rotor commands\n", runtime::shutdown_signal());
      break;
    }
    if (!cmd_mode && st.alloc.mode == flight::FlightMode::kDisarmed) break;  // failsafe disarm
    if ((!cmd_mode || f.duration_s > 0.0) && t - r.t_arm >= f.duration_s) {
      if (cmd_mode) std::printf("[omav_fc] --duration %.1f s reached: orderly disarm\n", f.duration_s);
      break;
    }
  }
  return r;
}

// Writes one output file; false (reported) if it could not be written completely.
template <typename Write>
bool write_output(const std::string& path, Write&& write) {
  try {
    write(path);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: cannot write " << path << ": " << e.what() << "\n";
    return false;
  }
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("write failed");
}

// ---- report: disarm, join, write every output (each write checked) -------------------------
int report(const Options& o, Flight& f, const RunResult& r, HealthCsv& health) {
  fc::FlightRuntime& rt = *f.rt;
  if (f.command_mode()) {
    f.link->set_accepting(false);  // commands still arriving: `unavailable`
    f.server->stop();              // joins the operator thread; removes the socket file
  }
  f.dds.stop_node();  // joins the DDS threads (a command in flight: `unavailable`)
  rt.stop(0.1);
  f.dds.stop_mocap();
  f.writer->stop();  // after the producer: every pushed row is drained
  const telemetry::LogWriterStats& ls = f.writer->stats();
  const double t_end = rt.now_s();
  const flight::FlightStatus& st = rt.status();
  std::printf("%s\n", fc::status_line(rt, st, t_end).c_str());

  nlohmann::json summary = fc::runtime_summary(rt, st, f.sim());
  summary["scenario"] = f.scenario.name;
  summary["controller"] = f.controller_name;
  summary["armed"] = r.armed;
  summary["flight_s"] = t_end - r.t_arm;
  summary["shutdown_signal"] = runtime::shutdown_signal();
  summary["memory_locked"] = f.process.memory_locked;
  summary["hal"] = o.hal;
  summary["arm"] = o.arm_auto ? "auto" : "operator";
  {
    nlohmann::json changes = nlohmann::json::array();
    for (const ModeChange& m : r.modes)
      changes.push_back({{"t_s", m.t_s}, {"from", flight::to_string(m.from)}, {"to", flight::to_string(m.to)},
                         {"cause", flight::to_string(m.cause)}});
    summary["flight_modes"]["changes_seen"] = changes;  // as the telemetry thread saw them (100 Hz)
    summary["flight_modes"]["changes_not_kept"] = r.modes_not_kept;
  }
  if (f.command_mode()) {
    const fc::OperatorLinkCounters& c = f.link->counters();
    runtime::HistogramSnapshot h;
    f.link->kill_to_zero().snapshot(h);
    const auto& sc = f.server->server().counters();
    summary["operator"] = {
        {"socket_path", f.ops_cfg.server.socket_path},
        {"trajectory_slots", f.slots->size()},
        {"requests", sc.requests.load()},
        {"submitted", c.submitted.load()},
        {"replied", c.replied.load()},
        {"withdrawn", c.withdrawn.load()},
        {"ring_full", c.ring_full.load()},
        {"not_running", c.not_running.load()},
        {"stale", c.stale.load()},
        {"reply_lost", c.reply_lost.load()},
        // kill: command queued → HAL write of all-zero rotor commands (allocation stage 2).
        {"kill_to_zero_us", {{"n", h.n}, {"max", h.max_us()}, {"p50", h.quantile_us(0.5)},
                             {"last", f.link->last_kill_to_zero_ns() >= 0
                                          ? static_cast<double>(f.link->last_kill_to_zero_ns()) * 1e-3 : -1.0},
                             // ... of which: queued until the release of the stage-2 tick that took it
                             // (≤ one period), and that tick's own delay (wake-up + compute)
                             {"last_queued", static_cast<double>(f.link->last_kill_queued_ns()) * 1e-3},
                             {"last_stage", static_cast<double>(f.link->last_kill_stage_ns()) * 1e-3}}},
        {"kills_not_zero", f.link->kills_not_zero()},
        {"allocation_period_us", 1e6 / f.rtp.allocation_rate_hz},
    };
  }
  if (!f.sim()) summary["can"] = f.can.summary(runtime::monotonic_ns());
  if (f.dds.active()) summary["dds"] = fc::dds_summary(f.dds, o.state_dds);
  summary["log"] = {{"ring_rows", f.log->capacity()},
                    {"ring_high_water", f.log->high_water()},
                    {"rows_pushed", f.log->pushed()},
                    {"rows_written", ls.rows_written},
                    {"rows_not_written", ls.rows_not_written},
                    {"write_errors", ls.write_errors},
                    {"metrics_errors", ls.metrics_errors},
                    {"error", ls.error},
                    {"writer_policy", f.writer->policy() == SCHED_OTHER ? "SCHED_OTHER" : "other"},
                    {"health_rows_not_written", health.rows_not_written}};

  bool ok = true;  // (the directory was created by activate())
  ok &= write_output(o.out_dir + "/runtime.json", [&](const std::string& p) { write_text(p, summary.dump(2) + "\n"); });
  if (!health.close()) {
    std::cerr << "omav_fc: cannot write " << health.path << ": " << health.error << " ("
              << health.rows_not_written << " rows not written)\n";
    ok = false;
  }
  if (ls.write_errors > 0 || ls.rows_not_written > 0) {
    std::cerr << "omav_fc: cannot write " << o.out_dir << "/log.csv: " << ls.error << " (" << ls.rows_not_written
              << " rows not written, " << ls.write_errors << " I/O errors)\n";
    ok = false;
  }
  if (f.log->dropped() > 0) std::cerr << "omav_fc: log.csv misses " << f.log->dropped() << " rows (ring full)\n";
  telemetry::RunMetrics met;
  met.scenario = f.scenario.name;
  met.controller = f.controller_name;
  met.disturbance = o.disturbance;
  bool metrics_ok = true;
  try {  // after disarm, not real-time: reads the error series back (tracking_accumulator.hpp)
    f.writer->metrics().finish(met);
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: cannot compute " << o.out_dir << "/metrics.json: " << e.what() << "\n";
    metrics_ok = false;
    ok = false;
  }
  met.tilt_rate_limit_rad_s = f.vehicle.geometry.tilt_rate_limit_rad_s;
  runtime::LoopHealthSnapshot ns;
  runtime::snapshot(rt.nmpc.health, ns);
  met.compute_ms.p50 = ns.compute.quantile_us(0.5) * 1e-3;
  met.compute_ms.p99 = ns.compute.quantile_us(0.99) * 1e-3;
  met.compute_ms.max = ns.compute.max_us() * 1e-3;
  met.deadline_misses = rt.nmpc.health.overruns.load() + rt.alloc.health.overruns.load();
  met.state_samples_rejected = st.alloc.samples_withheld;
  met.nmpc_not_converged = st.control.counters.not_converged;
  met.nmpc_deadline_exits = st.control.counters.deadline_exits;
  if (metrics_ok)
    ok &= write_output(o.out_dir + "/metrics.json", [&](const std::string& p) { telemetry::write_metrics_json(met, p); });
  std::printf("%s", telemetry::format_table(met).c_str());
  if (!ok) {
    std::fprintf(stderr, "omav_fc: some outputs in %s were not written (see above)\n", o.out_dir.c_str());
    return 2;
  }
  std::printf("[omav_fc] wrote %s/{log.csv,metrics.json,health.csv,runtime.json}\n", o.out_dir.c_str());
  return r.armed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"omav_fc: onboard flight controller (NMPC 100 Hz, allocation 200 Hz)"};
  Options o;
  double duration = 0.0;
  std::vector<std::string> fault_specs;
  bool self_test = false;
  app.add_option("--hal", o.hal, "hardware abstraction: sim|can")->check(CLI::IsMember({"sim", "can"}));
  app.add_option("--iface", o.iface, "--hal can: CAN interface (default: config can.iface)");
  app.add_option("--state-port", o.state_port, "--hal can: UDP port of the state input on 127.0.0.1")
      ->check(CLI::Range(1, 65535));
  app.add_option("--config", o.config_path, "configuration file");
  auto* scen = app.add_option("--scenario", o.scenario, "scenario name from the config");
  app.add_option("--trajectory", o.trajectory, "fly a trajectory file (docs/trajectory-format.md) instead of a scenario")
      ->excludes(scen);
  app.add_option("--controller", o.controller, "controller (default: the best available)");
  auto* dur = app.add_option("--duration", duration,
                             "--arm auto: flight time in s, finite and > 0 (default: the scenario's); command mode: "
                             "optional maximum run time (default: until SIGINT/SIGTERM)");
  app.add_option("--out", o.out_dir, "output directory");
  app.add_option("--disturbance", o.disturbance, "default|off")->check(CLI::IsMember({"default", "off"}));
  app.add_option("--fault", fault_specs, faults::fault_help());
  app.add_flag("--no-rt", o.no_rt, "do not request SCHED_FIFO/affinity/mlockall");
  app.add_flag("--self-test-monitors", self_test, "check the heap/lock hooks and exit");
  std::string arm_mode{"operator"};
  app.add_option("--arm", arm_mode,
                 "auto: arm at once and fly the scenario for --duration (benches, tests); operator (default): "
                 "wait for omav_ctl's arm on the operator socket, run until SIGINT/SIGTERM")
      ->check(CLI::IsMember({"auto", "operator"}));
  std::string state_src{"hal"};
  app.add_option("--state", state_src,
                 "hal (default): the state input of the HAL (sim world, or UDP with --hal can); dds: ROS 2 odometry "
                 "(rt/<dds.namespace>/odometry) over DDS; with --hal sim the simulated mocap publishes it")
      ->check(CLI::IsMember({"hal", "dds"}));
  CLI11_PARSE(app, argc, argv);
  if (self_test) return self_test_monitors();
  o.arm_auto = arm_mode == "auto";
  o.state_dds = state_src == "dds";
  if (!o.arm_auto && (*scen || !o.trajectory.empty())) {
    std::cerr << "omav_fc: --scenario and --trajectory are flown only with --arm auto; in command mode the "
                 "operator sends `track FILE` (docs/operator-protocol.md)\n";
    return 2;
  }
  if (*dur) {
    if (!std::isfinite(duration) || !(duration > 0.0) || duration > 1e6) {
      std::cerr << "omav_fc: --duration " << duration << ": expected a finite number of seconds in (0, 1e6]\n";
      return 2;
    }
    o.duration_s = duration;
  }
  try {
    for (const auto& spec : fault_specs) faults::add_fault(spec, o.faults);
  } catch (const std::invalid_argument& e) {
    std::cerr << "omav_fc: " << e.what() << "\n";
    return 2;
  }
  if (o.faults.odometry_vanish_at_s >= 0.0 && !(o.state_dds && o.hal == "sim")) {
    std::cerr << "omav_fc: --fault odometry-vanish needs --hal sim --state dds (the simulated mocap's publisher)\n";
    return 2;
  }
  try {
    Flight f;
    if (const int rc = configure(o, f); rc != 0) return rc;
    HealthCsv health;
    activate(o, f, health);
    const RunResult r = run(f, health);
    return report(o, f, r, health);
  } catch (const config::ConfigError& e) {
    std::cerr << "omav_fc: " << e.what() << "\n";
    return 2;
  } catch (const trajectory::TrajectoryFileError& e) {
    std::cerr << "omav_fc: trajectory file error (not armed): " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: " << e.what() << "\n";
    return 2;
  }
}
