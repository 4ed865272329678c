// omav_sim — runs a scenario in lock-step simulated time with the onboard flight code and
// reports tracking statistics (paper Fig. 8), tilt rates, saturation and compute times.
//   --trajectory FILE            fly a trajectory file (docs/trajectory-format.md) instead of
//                                --scenario: from its first point to its end, same outputs
//   --export-trajectory FILE     write --scenario as a trajectory file (at --rate HZ, default
//                                100; --duration; --export-pose-only) and exit, no simulation
//   --mission FILE               play timed operator commands (docs/operator-protocol.md) through
//                                the mode machine from the ground; events.csv lists each
//                                command's reply and each mode change
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/config/config_error.hpp"
#include "app/config/scenario_config.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/ops/command_text.hpp"
#include "app/ops/mission_file.hpp"
#include "app/omav_sim/sim_runner.hpp"
#include "app/trajectory/trajectory_export.hpp"
#include "app/trajectory/trajectory_file.hpp"
#include "app/trajectory/trajectory_scenario.hpp"

int main(int argc, char** argv) {
  using namespace omav;
  CLI::App app{"omav_sim: lock-step simulation of the omav flight stack"};
  std::string config_file = "config/omav.yaml";
  std::string out_dir = "out";
  std::string disturbance = "default";
  simrun::SimOptions opt;
  double duration = 0.0;
  std::uint64_t seed = 0;
  app.add_option("--config", config_file, "configuration file")->check(CLI::ExistingFile);
  auto* scen = app.add_option("--scenario", opt.scenario, "scenario: figure8|figure8-fast|translation|hover|step (or any in the config)");
  auto* traj = app.add_option("--trajectory", opt.trajectory, "fly a trajectory file (docs/trajectory-format.md) instead of a scenario");
  traj->excludes(scen);
  auto* mis = app.add_option("--mission", opt.mission,
                             "play a mission file (timed operator commands, docs/operator-protocol.md) from the ground");
  mis->excludes(scen)->excludes(traj);
  std::string export_file;
  double export_rate = 100.0;
  bool export_pose_only = false;
  auto* exp_opt = app.add_option("--export-trajectory", export_file,
                             "write --scenario as a trajectory file and exit (docs/trajectory-format.md)");
  exp_opt->excludes(traj)->excludes(mis);
  app.add_option("--rate", export_rate, "--export-trajectory: rows per second, 10..10000 (default 100)")->needs(exp_opt);
  app.add_flag("--export-pose-only", export_pose_only, "--export-trajectory: only t, position, quaternion")->needs(exp_opt);
  app.add_option("--controller", opt.controller, "controller (default: the best available)")
      ->check(CLI::IsMember(flight::controller_names()));
  app.add_option("--disturbance", disturbance, "default: the configured disturbances and model mismatch; off: none")
      ->check(CLI::IsMember({"default", "off"}));
  auto* dur = app.add_option("--duration", duration, "duration [s], finite and > 0 (default: the scenario's)");
  auto* sd = app.add_option("--seed", seed, "random seed (default: sim.seed)");
  app.add_option("--out", out_dir, "output folder for log.csv and metrics.json");
  app.add_flag("--nmpc-cpu-deadline", opt.nmpc_cpu_deadline,
               "apply nmpc.qp_feedback_budget_us on this thread's CPU clock as omav_fc does (the run then "
               "depends on the host's load; default: no clock, solves end by convergence or qp_max_iterations)");
  std::vector<std::string> fault_specs;
  app.add_option("--fault", fault_specs, faults::fault_help());
  std::vector<std::string> overrides;
  app.add_option("--set", overrides, "override a config value, e.g. --set nmpc.apply=zoh (repeatable)");
  CLI11_PARSE(app, argc, argv);

  opt.disturbances = disturbance == "default";
  if (*dur) opt.duration_s = duration;
  if (*sd) opt.seed = seed;
  try {
    for (const auto& f : fault_specs) faults::add_fault(f, opt.faults);
    if (opt.faults.odometry_vanish_at_s >= 0.0)
      throw std::invalid_argument("--fault odometry-vanish: omav_sim has no DDS odometry (omav_fc --hal sim --state dds)");
    config::YamlNode root = config::YamlNode::load_file(config_file);
    // The scenario's own overrides first (scenarios.<name>.set), then the command line's.
    if (opt.trajectory.empty() && opt.mission.empty())
      for (const auto& o : config::scenario_overrides(root, opt.scenario)) root.set_override(o);
    for (const auto& o : overrides) root.set_override(o);
    if (!export_file.empty()) {
      const config::Scenario sc = config::parse_scenario(root, opt.scenario);
      trajectory::ExportOptions eo;
      eo.duration_s = opt.duration_s ? *opt.duration_s : sc.duration_s;
      eo.rate_hz = export_rate;
      eo.pose_only = export_pose_only;
      char rate[32];
      std::snprintf(rate, sizeof rate, "%g", export_rate);
      eo.comment = "scenario " + opt.scenario + " of " + config_file + ", exported by omav_sim --export-trajectory at " +
                   rate + " Hz";
      trajectory::export_trajectory_file(*sc.reference, eo, export_file);
      std::cout << "wrote " << export_file << " (scenario " << opt.scenario << ", " << eo.duration_s << " s at "
                << export_rate << " Hz)\n";
      try {  // what --trajectory would say about it (a step scenario is not flyable as a file)
        trajectory::load_trajectory_scenario(root, export_file);
      } catch (const trajectory::TrajectoryFileError& e) {
        std::cerr << "omav_sim: warning: --trajectory would refuse this file: " << e.what() << "\n";
      }
      return 0;
    }
    if (!opt.trajectory.empty()) {  // checked again (and flown) by run_simulation
      const std::string note = trajectory::moving_end_note(trajectory::load_trajectory_scenario(root, opt.trajectory));
      if (!note.empty()) std::cerr << "omav_sim: note: " << note << "\n";
    }
    simrun::SimRun run = simrun::run_simulation(root, opt);
    // The mission's events, as they happened.
    std::vector<std::string> event_lines;
    for (const simrun::MissionEvent& e : run.events) {
      char t[32];
      std::snprintf(t, sizeof t, "%.3f", e.t_s);
      if (e.is_command)
        event_lines.push_back(std::string(t) + ",command,\"line " + std::to_string(e.line) + ": " +
                              ops::command_text(e.command) + " -> " + ops::reply_text(e.reply) + "\"");
      else
        event_lines.push_back(std::string(t) + ",mode,\"" + flight::to_string(e.mode) +
                              (e.cause != flight::ModeCause::kNone ? std::string(" (") + flight::to_string(e.cause) + ")"
                                                                   : std::string()) +
                              "\"");
    }
    for (const std::string& l : event_lines) std::cout << l << "\n";
    if (run.events_dropped > 0) std::cerr << "omav_sim: " << run.events_dropped << " mission events not recorded\n";
    std::cout << telemetry::format_table(run.metrics);
    // Every output is attempted and each failure reported; the run fails if any is missing.
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) std::cerr << "omav_sim: cannot create " << out_dir << ": " << ec.message() << "\n";
    bool ok = true;
    auto attempt = [&](const std::string& path, auto&& write) {
      try {
        write(path);
      } catch (const std::exception& e) {
        std::cerr << "omav_sim: cannot write " << path << ": " << e.what() << "\n";
        ok = false;
      }
    };
    attempt(out_dir + "/log.csv", [&](const std::string& p) { run.log.write_csv(p, run.n_units, run.n_rotors); });
    attempt(out_dir + "/metrics.json", [&](const std::string& p) { telemetry::write_metrics_json(run.metrics, p); });
    if (!opt.mission.empty())
      attempt(out_dir + "/events.csv", [&](const std::string& p) {
        std::ofstream f(p);
        f << "t_s,kind,text\n";
        for (const std::string& l : event_lines) f << l << "\n";
        f.close();
        if (!f) throw std::runtime_error("write failed");
      });
    if (!ok) return 2;
    std::cout << "wrote " << out_dir << "/log.csv" << (opt.mission.empty() ? "" : ", events.csv") << " and " << out_dir
              << "/metrics.json\n";
  } catch (const config::ConfigError& e) {
    std::cerr << "omav_sim: configuration error: " << e.what() << "\n";
    return 2;
  } catch (const trajectory::TrajectoryFileError& e) {
    std::cerr << "omav_sim: trajectory file error: " << e.what() << "\n";
    return 2;
  } catch (const ops::MissionError& e) {
    std::cerr << "omav_sim: mission file error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "omav_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
