#pragma once
// Builds a named controller stack (wrench controller + optional disturbance observer) from
// the configuration, at start-up. The list of names is the CLI's `--controller` choices.
// Composition layer (omav_compose): it parses YAML (app/config), so it is not part of
// omav_flight, which links only core and hal. Namespace kept as omav::flight for its callers.
#include <memory>
#include <string>
#include <vector>

#include "app/config/vehicle_config.hpp"
#include "core/control/disturbance_observer.hpp"
#include "core/control/wrench_controller.hpp"

namespace omav::flight {

struct ControllerContext {
  const config::YamlNode& root;          // the whole configuration file
  const config::VehicleConfig& vehicle;  // already parsed and validated
  // The NMPC's feedback budget (nmpc.qp_feedback_budget_us) runs on the calling thread's CPU
  // clock (omav_fc). false: no clock, the budget is inert and a solve ends by convergence or
  // qp_max_iterations only, so a lock-step simulation (omav_sim) is the same on any host load.
  bool nmpc_cpu_deadline{true};
};

struct ControllerStack {
  std::string name;
  std::unique_ptr<WrenchController> controller;
  std::unique_ptr<DisturbanceObserver> observer;  // null: no disturbance estimate (zero)
};

/// Names accepted by make_controller, best first.
std::vector<std::string> controller_names();
/// The best controller available (what `tools/omav sim` runs).
std::string default_controller_name();
/// Throws ConfigError (bad config section) or std::invalid_argument (unknown name).
ControllerStack make_controller(const std::string& name, const ControllerContext& ctx);

}  // namespace omav::flight
