#include "app/trajectory/trajectory_scenario.hpp"

#include <cstdio>
#include <memory>

#include "app/config/nmpc_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/trajectory/trajectory_feasibility.hpp"
#include "app/trajectory/trajectory_file.hpp"

namespace omav::trajectory {

void load_trajectory(const config::YamlNode& root, const std::string& path, SampledTrajectory& out) {
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  const nmpc::NmpcParams nmpc = config::parse_nmpc(root, vehicle.limits);
  const TrajectoryTable table = read_trajectory_file(path);
  assign_table(table, out);
  try {
    check_feasible(table, out, vehicle.body, nmpc);
  } catch (...) {
    out.assign(nullptr, 0, SampleColumns{});  // holds no points: never flown
    throw;
  }
}

config::Scenario load_trajectory_scenario(const config::YamlNode& root, const std::string& path) {
  auto ref = std::make_unique<SampledTrajectory>();  // ~3.5 MB, once, at start-up
  load_trajectory(root, path, *ref);
  config::Scenario sc;
  sc.name = "trajectory:" + path;
  sc.duration_s = ref->end_s();
  sc.reference = std::move(ref);
  return sc;
}

std::string moving_end_note(const config::Scenario& sc) {
  const ReferencePoint r = sc.reference->evaluate(sc.duration_s);
  const double v = r.v_W_m_s.norm(), w = r.w_B_rad_s.norm(), a = r.a_W_m_s2.norm();
  if (v < 1e-3 && w < 1e-3 && a < 1e-2) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "the trajectory ends moving (|v| = %.3g m/s, |w| = %.3g rad/s, |a| = %.3g m/s^2 at t = %.4g s); "
                "after its end the reference holds the last pose at rest",
                v, w, a, sc.duration_s);
  return buf;
}

}  // namespace omav::trajectory
