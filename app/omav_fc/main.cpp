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
// Parts: fc_flight.hpp (options, the Flight), operator_handlers (command mode), dds_hooks (ROS 2
// wiring), health_csv.hpp, shutdown_report (the last stage), monitor_self_test.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/config/flight_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/omav_fc/dds_hooks.hpp"
#include "app/omav_fc/fc_flight.hpp"
#include "app/omav_fc/health_csv.hpp"
#include "app/omav_fc/monitor_self_test.hpp"
#include "app/omav_fc/operator_handlers.hpp"
#include "app/omav_fc/report.hpp"
#include "app/omav_fc/shutdown_report.hpp"
#include "app/runtime/heap_hook.hpp"
#include "app/runtime/signals.hpp"
#include "app/trajectory/trajectory_file.hpp"
#include "app/trajectory/trajectory_scenario.hpp"
#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/state_on_reference.hpp"

using namespace omav;
using namespace omav::fc;

namespace {

// ---- configure: parse, allocate, validate ---------------------------------------------------
// Returns 0, or the exit code of a refusal (its message printed).
int configure(const Options& o, Flight& f) {
  auto root = config::YamlNode::load_file(o.config_path);
  // A flown scenario's own overrides (scenarios.<name>.set), as omav_sim applies them.
  if (o.arm_auto && o.trajectory.empty())
    for (const auto& a : config::scenario_overrides(root, o.scenario)) root.set_override(a);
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
  // ROS 2 over DDS (dds_hooks.hpp): the node, and with --state dds the state input.
  if (const int rc = fc::compose_flight_dds(o, root, f, setup); rc != 0) return rc;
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
