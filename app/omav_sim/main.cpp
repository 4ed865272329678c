// omav_sim — runs a scenario in lock-step simulated time with the onboard flight code and
// reports tracking statistics (paper Fig. 8), tilt rates, saturation and compute times.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/config/config_error.hpp"
#include "app/config/scenario_config.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/omav_sim/sim_runner.hpp"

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
  app.add_option("--scenario", opt.scenario, "scenario: figure8|figure8-fast|translation|hover|step (or any in the config)");
  app.add_option("--controller", opt.controller, "controller (default: the best available)")
      ->check(CLI::IsMember(flight::controller_names()));
  app.add_option("--disturbance", disturbance, "default: the configured disturbances and model mismatch; off: none")
      ->check(CLI::IsMember({"default", "off"}));
  auto* dur = app.add_option("--duration", duration, "duration [s], finite and > 0 (default: the scenario's)");
  auto* sd = app.add_option("--seed", seed, "random seed (default: sim.seed)");
  app.add_option("--out", out_dir, "output folder for log.csv and metrics.json");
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
    config::YamlNode root = config::YamlNode::load_file(config_file);
    for (const auto& o : overrides) root.set_override(o);
    simrun::SimRun run = simrun::run_simulation(root, opt);
    std::filesystem::create_directories(out_dir);
    run.log.write_csv(out_dir + "/log.csv", run.n_units, run.n_rotors);
    telemetry::write_metrics_json(run.metrics, out_dir + "/metrics.json");
    std::cout << telemetry::format_table(run.metrics);
    std::cout << "wrote " << out_dir << "/log.csv and " << out_dir << "/metrics.json\n";
  } catch (const config::ConfigError& e) {
    std::cerr << "omav_sim: configuration error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "omav_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
