#include "app/trajectory/trajectory_scenario.hpp"

#include <memory>

#include "app/config/nmpc_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/trajectory/trajectory_feasibility.hpp"
#include "app/trajectory/trajectory_file.hpp"

namespace omav::trajectory {

config::Scenario load_trajectory_scenario(const config::YamlNode& root, const std::string& path) {
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  const nmpc::NmpcParams nmpc = config::parse_nmpc(root, vehicle.limits);
  const TrajectoryTable table = read_trajectory_file(path);
  auto ref = std::make_unique<SampledTrajectory>();  // ~3.5 MB, once, at start-up
  assign_table(table, *ref);
  check_feasible(table, *ref, vehicle.body, nmpc);
  config::Scenario sc;
  sc.name = "trajectory:" + path;
  sc.duration_s = ref->end_s();
  sc.reference = std::move(ref);
  return sc;
}

}  // namespace omav::trajectory
