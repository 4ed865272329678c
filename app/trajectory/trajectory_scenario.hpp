#pragma once
// `--trajectory FILE` for omav_sim and omav_fc: the file (trajectory_file.hpp) as a scenario,
// flown from its first point (t = 0, take-off) to its last (the duration). Everything is
// checked here, before arming: the format, then dynamic feasibility against the NMPC bounds
// of the configuration (`root`, overrides applied) for its vehicle model. The reference is a
// SampledTrajectory allocated once here (its fixed storage) and evaluated allocation-free.
#include <string>

#include "app/config/scenario_config.hpp"
#include "app/config/yaml_reader.hpp"
#include "core/reference/sampled_trajectory.hpp"

namespace omav::trajectory {

/// Throws TrajectoryFileError ("FILE:LINE: reason") or config::ConfigError.
config::Scenario load_trajectory_scenario(const config::YamlNode& root, const std::string& path);

/// The same checks, into an existing (pre-allocated) trajectory: `track FILE` slots. Not for
/// real-time threads (reads the file, allocates the table). On error `out` holds no points.
void load_trajectory(const config::YamlNode& root, const std::string& path, SampledTrajectory& out);

/// Empty if the trajectory ends at rest; else a note that the reference stops there (after its
/// end the reference holds the last pose at rest: a step in velocity the NMPC sees a horizon
/// ahead, so the vehicle brakes during the last N·Δt of the flight).
std::string moving_end_note(const config::Scenario& sc);

}  // namespace omav::trajectory
