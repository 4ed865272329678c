#pragma once
// omav_fc's ROS 2 / DDS composition (issue 13), kept out of main.cpp: reads `dds:`, builds
// the DDS node (dds_node.hpp) when dds.enabled or --state dds, and with --state dds and
// --hal sim the simulated mocap (dds_mocap.hpp) that publishes the world's state as odometry.
// Built without Cyclone DDS (-DOMAV_DDS=OFF), asking for DDS is a start-up error.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/config/yaml_reader.hpp"
#include "app/faults/fault_plan.hpp"
#include "app/omav_fc/dds_node.hpp"
#include "hal/state_input.hpp"

namespace omav::fc {

class FlightRuntime;
using DdsHooksFor = DdsNodeHooks;

struct DdsParts {
  struct Impl;
  std::unique_ptr<Impl> impl;  // null: no DDS in this run
  DdsParts();
  ~DdsParts();
  bool active() const noexcept { return impl != nullptr; }
  /// --state dds: the odometry as the allocation thread's state input (else null).
  hal::StateInput* state_input() noexcept;
  /// Joins the DDS node's threads (before the operator link stops taking commands).
  void stop_node();
  /// Joins the mocap thread (after the flight threads stopped).
  void stop_mocap();
};

/// Start-up. world_samples: the sim world's state input (--hal sim), else null. False with
/// *err set when `dds:` asks for something this build or run cannot do.
bool compose_dds(const config::YamlNode& root, bool state_dds, hal::StateInput* world_samples,
                 std::int64_t world_period_ns, const faults::FaultPlan& faults, bool no_rt, DdsHooksFor hooks,
                 DdsParts& out, std::string* err);
/// After FlightRuntime::start() (the time base): start the DDS threads.
void start_dds(DdsParts& parts, const FlightRuntime& rt);
/// runtime.json "dds".
nlohmann::json dds_summary(const DdsParts& parts, bool state_dds);

}  // namespace omav::fc
