// omav_fc — the onboard flight controller binary (issue 5).
//   omav_fc --hal sim [--config FILE] [--scenario NAME] [--controller NAME] [--duration S]
//           [--out DIR] [--disturbance default|off] [--fault KIND@T ...] [--no-rt]
// configure (parse, allocate, validate) → start threads disarmed → arm → track → disarm.
// Writes DIR/log.csv and DIR/metrics.json (same as omav_sim), DIR/health.csv (one row per
// status period) and DIR/runtime.json (per-thread timing, heap/lock monitor, failsafe).
// SIGINT/SIGTERM: orderly disarm (zero rotor commands), outputs written, exit 0.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "app/config/pd_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/omav_fc/can_bridge.hpp"
#include "app/omav_fc/flight_runtime.hpp"
#include "app/omav_fc/report.hpp"
#include "app/runtime/heap_hook.hpp"
#include "app/runtime/signals.hpp"
#include "app/telemetry/tracking_metrics.hpp"
#include "core/reference/state_on_reference.hpp"

using namespace omav;

namespace {

bool parse_fault(const std::string& spec, fc::FaultPlan& f) {
  const auto at = spec.find('@');
  if (at == std::string::npos) return false;
  const std::string kind = spec.substr(0, at);
  double t = 0.0;
  double magnitude = kind == "cpu-freeze" ? 100.0 : 10.0;  // cpu-freeze: ms; state-jump: metres
  try {
    std::size_t used = 0;
    const std::string rest = spec.substr(at + 1);
    t = std::stod(rest, &used);
    if (used < rest.size()) {
      if ((kind != "state-jump" && kind != "cpu-freeze") || rest[used] != ':') return false;
      std::size_t used_m = 0;
      const std::string m = rest.substr(used + 1);
      magnitude = std::stod(m, &used_m);
      if (used_m != m.size()) return false;
    }
  } catch (...) {
    return false;
  }
  if (!std::isfinite(t) || t < 0.0 || !std::isfinite(magnitude)) return false;
  if (kind == "cpu-freeze") {
    if (!(magnitude > 0.0 && magnitude <= 1000.0)) return false;
    f.cpu_freeze_at_s = t;
    f.cpu_freeze_ms = magnitude;
  } else if (kind == "state-jump") {
    f.state_jump_at_s = t;
    f.state_jump_m = magnitude;
  } else if (kind == "state-stale") f.state_stale_at_s = t;
  else if (kind == "state-nan") f.state_nan_at_s = t;
  else if (kind == "actuator-error") f.actuator_error_at_s = t;
  else if (kind == "nmpc-fail") f.nmpc_fail_at_s = t;
  else return false;
  return true;
}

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"omav_fc: onboard flight controller (NMPC 100 Hz, allocation 200 Hz)"};
  std::string hal = "sim", config_path = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
  std::string scenario_name = "figure8", controller_name, out_dir = "out/fc", disturbance = "default";
  double duration_s = -1.0;
  std::string iface;  // --hal can: CAN interface (default: config can.iface)
  int state_port = 47800;
  std::vector<std::string> faults;
  bool no_rt = false, self_test = false;
  app.add_option("--hal", hal, "hardware abstraction: sim|can")->check(CLI::IsMember({"sim", "can"}));
  app.add_option("--iface", iface, "--hal can: CAN interface (default: config can.iface)");
  app.add_option("--state-port", state_port, "--hal can: UDP port of the state input on 127.0.0.1")
      ->check(CLI::Range(1, 65535));
  app.add_option("--config", config_path, "configuration file");
  app.add_option("--scenario", scenario_name, "scenario name from the config");
  app.add_option("--controller", controller_name, "controller (default: the best available)");
  app.add_option("--duration", duration_s, "flight time in s (default: the scenario's)");
  app.add_option("--out", out_dir, "output directory");
  app.add_option("--disturbance", disturbance, "default|off")->check(CLI::IsMember({"default", "off"}));
  app.add_option("--fault", faults, "inject KIND@T: state-stale, state-nan, state-jump (2 samples off by 10 m in x; state-jump@T:M for M metres), cpu-freeze (the sim/alloc CPU held 100 ms; cpu-freeze@T:MS), actuator-error, nmpc-fail");
  app.add_flag("--no-rt", no_rt, "do not request SCHED_FIFO/affinity/mlockall");
  app.add_flag("--self-test-monitors", self_test, "check the heap/lock hooks and exit");
  CLI11_PARSE(app, argc, argv);
  if (self_test) return self_test_monitors();

  // ---- configure: parse, allocate, validate -----------------------------------------------
  fc::FaultPlan fault_plan;
  for (const auto& f : faults)
    if (!parse_fault(f, fault_plan)) {
      std::cerr << "omav_fc: --fault " << f << ": expected KIND@SECONDS (state-jump@SECONDS[:METRES], cpu-freeze@SECONDS[:MS]) with KIND one of "
                << "state-stale|state-nan|state-jump|cpu-freeze|actuator-error|nmpc-fail\n";
      return 2;
    }
  try {
    const auto root = config::YamlNode::load_file(config_path);
    const config::VehicleConfig vehicle = config::parse_vehicle(root);
    runtime::RuntimeParams rtp = config::parse_runtime(root);
    if (no_rt) {
      rtp.lock_memory = false;
      for (auto* t : {&rtp.nmpc, &rtp.allocation, &rtp.sim}) {
        t->fifo = false;
        t->cpu = -1;
      }
    }
    config::Scenario scenario = config::parse_scenario(root, scenario_name);
    if (duration_s <= 0.0) duration_s = scenario.duration_s;
    if (controller_name.empty()) controller_name = flight::default_controller_name();
    flight::ControllerStack stack =
        flight::make_controller(controller_name, flight::ControllerContext{root, vehicle});
    fc::TakeoffReference reference(*scenario.reference);
    fc::FaultInjectingController faulty(*stack.controller, fault_plan.nmpc_fail_at_s, reference);
    PdController pd(vehicle.body, config::parse_pd(root), vehicle.limits);
    Allocator allocator(vehicle.geometry);

    sim::PlantParams pp = config::parse_sim(root, vehicle, disturbance == "default");
    sim::Plant plant(pp);
    const RigidBodyState x0 = state_on_reference(scenario.reference->evaluate(0.0));
    plant.reset(x0);
    fc::SimWorld world(plant, pp.state_rate_hz, fault_plan);

    const auto capacity = static_cast<std::size_t>((duration_s + 5.0) * rtp.allocation_rate_hz) + 100;
    telemetry::RunLog log(capacity);

    fc::FlightSetup setup;
    setup.rt = rtp;
    setup.model = vehicle.body;
    setup.reference = &reference;
    setup.controller = &faulty;
    setup.observer = stack.observer.get();
    setup.pd = &pd;
    setup.allocator = &allocator;
    setup.sim = &world;
    setup.state_input = &world.state_input();
    setup.actuator_output = &world.actuator_output();
    setup.log = &log;
    fc::CanBridge can_bridge;  // --hal can (declared before rt: outlives its threads)
    if (hal == "can") {
      std::string err, warn;
      if (!can_bridge.open(config::parse_can(root), iface, static_cast<std::uint16_t>(state_port), &err, &warn)) {
        std::cerr << "omav_fc: " << err << "\n";
        return 1;
      }
      if (!warn.empty()) std::cerr << "omav_fc: " << warn << "\n";
      can_bridge.apply(setup);
    }
    fc::FlightRuntime rt(setup);
    if (hal == "can") can_bridge.bind(rt);

    std::filesystem::create_directories(out_dir);
    std::vector<std::string> health_rows;
    health_rows.reserve(static_cast<std::size_t>(duration_s * rtp.status_rate_hz) + 100);

    if (!runtime::install_shutdown_handlers()) std::cerr << "omav_fc: warning: no signal handlers\n";
    const runtime::ProcessRtReport pr = runtime::setup_process(rtp.lock_memory);
    if (!pr.warning.empty()) std::cerr << "omav_fc: " << pr.warning << "\n";

    // ---- activate: threads up, RT attributes applied, loops running disarmed --------------
    rt.start(0.2);
    for (const fc::ThreadInfo* ti : {&rt.alloc, &rt.nmpc, &rt.simt}) {
      const auto& r = ti->rt_report;
      if (!r.warning.empty()) std::cerr << "omav_fc: " << r.warning << "\n";
      std::printf("[omav_fc] thread %-5s period %6.0f us  %s prio %d  cpu %d  stack %zu KiB\n",
                  ti->health.name, static_cast<double>(ti->health.period_ns) * 1e-3,
                  r.fifo_active ? "SCHED_FIFO" : "SCHED_OTHER", r.priority, r.cpu,
                  r.stack_prefaulted_bytes / 1024);
    }
    std::printf("[omav_fc] scenario %s, controller %s, %.1f s, memory %s\n", scenario.name.c_str(),
                controller_name.c_str(), duration_s, pr.memory_locked ? "locked" : "NOT locked");
    std::fflush(stdout);

    // ---- arm ----------------------------------------------------------------------------------
    const bool armed = rt.arm(2.0);
    if (!armed) std::cerr << "omav_fc: arming refused (no valid state?)\n";
    const double t_arm = rt.now_s();
    std::printf("[omav_fc] armed and tracking at t=%.3f s\n", t_arm);
    std::fflush(stdout);

    // ---- run: this thread is the non-real-time telemetry thread -----------------------------
    const double status_period = 1.0 / rtp.status_rate_hz;
    double next_status = t_arm + status_period;
    std::uint8_t last_mode = rt.mode.load();
    while (armed) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      const double t = rt.now_s();
      const std::uint8_t m = rt.mode.load();
      if (m != last_mode) {
        std::printf("[omav_fc] t=%.3f s mode %s -> %s (reason %s)\n", t,
                    runtime::to_string(static_cast<runtime::FlightMode>(last_mode)),
                    runtime::to_string(static_cast<runtime::FlightMode>(m)),
                    runtime::to_string(static_cast<runtime::FailsafeReason>(rt.reason.load())));
        last_mode = m;
      }
      if (t >= next_status) {
        std::printf("%s\n", fc::status_line(rt, t).c_str());
        std::fflush(stdout);
        health_rows.push_back(fc::health_csv_row(rt, t));
        if (hal == "can") std::printf("%s\n", can_bridge.status_line(runtime::monotonic_ns()).c_str());
        next_status += status_period;
      }
      if (runtime::shutdown_requested()) {
        std::printf("[omav_fc] signal %d: orderly disarm, zero rotor commands\n", runtime::shutdown_signal());
        break;
      }
      if (m == static_cast<std::uint8_t>(runtime::FlightMode::kDisarmed)) break;  // failsafe disarm
      if (t - t_arm >= duration_s) break;
    }

    // ---- disarm -----------------------------------------------------------------------------
    rt.stop(0.1);
    const double t_end = rt.now_s();
    std::printf("%s\n", fc::status_line(rt, t_end).c_str());

    nlohmann::json summary = fc::runtime_summary(rt, hal == "sim");
    summary["scenario"] = scenario.name;
    summary["controller"] = controller_name;
    summary["armed"] = armed;
    summary["flight_s"] = t_end - t_arm;
    summary["shutdown_signal"] = runtime::shutdown_signal();
    summary["memory_locked"] = pr.memory_locked;
    summary["hal"] = hal;
    if (hal == "can") summary["can"] = can_bridge.summary(runtime::monotonic_ns());
    std::ofstream(out_dir + "/runtime.json") << summary.dump(2) << "\n";
    {
      std::ofstream h(out_dir + "/health.csv");
      h << fc::health_csv_header() << "\n";
      for (const auto& row : health_rows) h << row << "\n";
    }
    log.write_csv(out_dir + "/log.csv", vehicle.geometry.n_units, vehicle.geometry.n_rotors());
    telemetry::RunMetrics met;
    met.scenario = scenario.name;
    met.controller = controller_name;
    telemetry::compute_tracking(log, vehicle.geometry.n_units, met);
    met.tilt_rate_limit_rad_s = vehicle.geometry.tilt_rate_limit_rad_s;
    runtime::LoopHealthSnapshot ns;
    runtime::snapshot(rt.nmpc.health, ns);
    met.compute_ms.p50 = ns.compute.quantile_us(0.5) * 1e-3;
    met.compute_ms.p99 = ns.compute.quantile_us(0.99) * 1e-3;
    met.compute_ms.max = ns.compute.max_us() * 1e-3;
    met.deadline_misses = rt.nmpc.health.overruns.load() + rt.alloc.health.overruns.load();
    telemetry::write_metrics_json(met, out_dir + "/metrics.json");
    std::printf("%s", telemetry::format_table(met).c_str());
    std::printf("[omav_fc] wrote %s/{log.csv,metrics.json,health.csv,runtime.json}\n", out_dir.c_str());
    return armed ? 0 : 1;
  } catch (const config::ConfigError& e) {
    std::cerr << "omav_fc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "omav_fc: " << e.what() << "\n";
    return 2;
  }
}
