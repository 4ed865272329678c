#include "app/omav_sim/sim_runner.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "app/config/flight_config.hpp"
#include "app/config/nmpc_config.hpp"
#include "app/config/pd_config.hpp"
#include "app/config/runtime_config.hpp"
#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/faults/failing_controller.hpp"
#include "app/faults/faulty_output.hpp"
#include "app/faults/sample_faults.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/flight/flight_step.hpp"
#include "app/ops/mission_file.hpp"
#include "app/trajectory/trajectory_scenario.hpp"
#include "app/runtime/rt_clock.hpp"
#include "core/control/pd_controller.hpp"
#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/state_on_reference.hpp"
#include "sim_hal/plant/ground.hpp"
#include "hal/time_base.hpp"
#include "sim_hal/sim_hal_adapters.hpp"

namespace omav::simrun {

namespace {
long divisor(double base_hz, double rate_hz, const char* what) {
  const double d = base_hz / rate_hz;
  const long n = std::lround(d);
  if (n < 1 || std::abs(d - static_cast<double>(n)) > 1e-9)
    throw std::invalid_argument(std::string(what) + " must divide the physics rate");
  return n;
}

flight::PlantTruth truth_of(const sim::Plant& plant) {
  flight::PlantTruth t;
  t.t_s = plant.time_s();
  t.x = plant.state();
  t.tilt_rad = plant.tilt_rad();
  t.tilt_rate_rad_s = plant.tilt_rate_rad_s();
  t.d = plant.disturbance();
  return t;
}

// The mission's trajectories, one pre-allocated slot per distinct file (start-up only).
struct MissionSlots {
  std::vector<std::unique_ptr<SampledTrajectory>> owned;
  flight::TrajectorySlots table;
};

void load_mission_slots(const config::YamlNode& root, std::vector<ops::MissionCommand>& mission, MissionSlots& out) {
  std::map<std::string, std::int32_t> slot_of;
  for (ops::MissionCommand& c : mission) {
    if (c.command.verb != flight::OperatorVerb::kTrack) continue;
    const std::string file = c.command.track_file;
    auto it = slot_of.find(file);
    if (it == slot_of.end()) {
      if (static_cast<int>(out.owned.size()) >= flight::TrajectorySlots::kMaxSlots)
        throw ops::MissionError(file, c.line, "more than " + std::to_string(flight::TrajectorySlots::kMaxSlots) +
                                                  " different trajectory files in one mission");
      auto t = std::make_unique<SampledTrajectory>();  // ~3.5 MB each, before the run
      trajectory::load_trajectory(root, file, *t);
      const auto slot = static_cast<std::int32_t>(out.owned.size());
      out.table.slot[static_cast<std::size_t>(slot)] = t.get();
      out.owned.push_back(std::move(t));
      out.table.n = static_cast<int>(out.owned.size());
      it = slot_of.emplace(file, slot).first;
    }
    c.command.track_slot = it->second;
  }
}
}  // namespace

SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool, void*), void* hook_ctx) {
  // ---- configure (parse, allocate, validate) ----
  const bool mission_mode = !opt.mission.empty();
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  sim::PlantParams pp = config::parse_sim(root, vehicle, opt.disturbances);
  if (opt.seed) pp.seed = *opt.seed;
  config::Scenario sc;
  std::vector<ops::MissionCommand> mission;
  MissionSlots slots;
  if (mission_mode) {
    mission = ops::load_mission(opt.mission);
    load_mission_slots(root, mission, slots);
    sc.name = "mission:" + opt.mission;
  } else {
    sc = opt.trajectory.empty() ? config::parse_scenario(root, opt.scenario)
                                : trajectory::load_trajectory_scenario(root, opt.trajectory);
  }
  if (opt.duration_s && (!std::isfinite(*opt.duration_s) || !(*opt.duration_s > 0.0) || *opt.duration_s > 1e6))
    throw std::invalid_argument("duration must be finite, > 0 s and <= 1e6 s");

  const std::string cname = opt.controller.empty() ? flight::default_controller_name() : opt.controller;
  flight::ControllerStack stack = flight::make_controller(cname, {root, vehicle, opt.nmpc_cpu_deadline});
  faults::FailingController controller(*stack.controller, opt.faults.nmpc_fail_at_s);
  PdController pd(vehicle.body, config::parse_pd(root), vehicle.limits);

  pp.ground.enabled = mission_mode;  // a mission starts on the ground
  sim::Plant plant(pp);
  sim::SimActuatorOutput plant_output(plant);
  faults::FaultyOutput output(plant_output, opt.faults.actuator_error_at_s);
  sim::SimStateInput state_in(plant);
  AllocationParams alloc_params = vehicle.allocation;
  alloc_params.min_power.period_s = 1.0 / opt.allocation_rate_hz;
  Allocator allocator(vehicle.geometry, alloc_params);
  faults::SampleFaults sample_faults(opt.faults);

  const long per_state = divisor(pp.physics_rate_hz, pp.state_rate_hz, "sim.state_rate_hz");
  const long per_ctrl = divisor(pp.physics_rate_hz, opt.control_rate_hz, "control rate");
  const long per_alloc = divisor(pp.physics_rate_hz, opt.allocation_rate_hz, "allocation rate");

  flight::FlightStepParams fp;
  fp.control_period_s = 1.0 / opt.control_rate_hz;
  fp.allocation_period_s = 1.0 / opt.allocation_rate_hz;
  fp.failsafe = config::parse_runtime(root).failsafe;
  fp.model = vehicle.body;
  fp.takeoff_grid_ns = hal::s_to_ns(1.0 / pp.state_rate_hz);
  fp.modes = config::parse_flight(root, nmpc::reference_bounds(config::parse_nmpc(root, vehicle.limits)));
  flight::FlightParts parts;
  parts.controller = &controller;
  parts.observer = stack.observer.get();
  parts.pd = &pd;
  parts.allocator = &allocator;
  parts.reference = mission_mode ? nullptr : sc.reference.get();
  parts.output = &output;
  parts.stopwatch = &runtime::monotonic_clock();  // compute times for the metrics only
  parts.slots = mission_mode ? &slots.table : nullptr;
  flight::FlightStep step(fp, parts);

  SimRun run;
  // Mission time 0 lies `preroll` after plant time 0: the state stream has filled the pre-arm
  // window by then (a mission may arm at 0).
  double preroll_s = 0.0;
  double last_command_s = 0.0;
  if (mission_mode) {
    plant.reset_disarmed(sim::ground_start_state(pp.ground));
    preroll_s = std::ceil(fp.modes.prearm.window_s / fp.allocation_period_s + 2.0) * fp.allocation_period_s;
    last_command_s = mission.empty() ? 0.0 : mission.back().t_s;
  } else {
    // Start on the reference at rest, actuators at hover.
    plant.reset(state_on_reference(sc.reference->evaluate(0.0)));
  }
  const double duration = opt.duration_s ? *opt.duration_s
                                         : (mission_mode ? last_command_s + kMissionTailS : sc.duration_s);
  const std::int64_t preroll_ns = hal::s_to_ns(preroll_s);

  const long steps = std::lround((duration + preroll_s) * pp.physics_rate_hz);
  run.n_units = vehicle.geometry.n_units;
  run.n_rotors = vehicle.geometry.n_rotors();
  run.log = telemetry::RunLog(static_cast<std::size_t>(steps / per_alloc + 2));
  run.events.reserve(mission.size() + 4096);
  std::vector<double> compute_ms;
  compute_ms.reserve(static_cast<std::size_t>(steps / per_ctrl + 2));
  std::uint64_t deadline_misses = 0;
  const std::int64_t alloc_ns = hal::s_to_ns(fp.allocation_period_s);
  const double freeze_from = opt.faults.cpu_freeze_at_s;
  const double freeze_to = freeze_from + opt.faults.cpu_freeze_ms * 1e-3;
  ops::MissionCursor cursor(mission);
  const ops::MissionCommand* pending = nullptr;  // due, not yet given (one per tick)
  bool flown = false;
  flight::Mode last_mode = flight::Mode::kDisarmed;
  auto record = [&run](const MissionEvent& e) noexcept {
    if (run.events.size() < run.events.capacity()) run.events.push_back(e);
    else ++run.events_dropped;
  };

  // ---- run ----
  if (loop_hook) loop_hook(true, hook_ctx);
  if (!mission_mode) {
    // Pre-flight, on the frozen world: arm two allocation ticks before t = 0 on a sample of the
    // exact initial state (the plant's noise sequence is not touched), track one tick before:
    // the flight step takes off at the next tick, t = 0.
    hal::StateMeasurement m0;
    m0.stamp_ns = -2 * alloc_ns;
    m0.seq = 0;
    m0.valid = true;
    m0.x = plant.state();
    flight::AllocationInput in;
    in.sample = &m0;
    in.command = flight::Command::kArm;
    step.allocate(-2 * alloc_ns, in);
    in.sample = nullptr;
    in.command = flight::Command::kTrack;
    const flight::AllocationOutput ao = step.allocate(-alloc_ns, in);
    if (!ao.took_off || ao.status.takeoff_ns != 0)
      throw std::logic_error("omav_sim: the flight step did not take off at t = 0");
    output.set_takeoff(0);
  }
  flight::TrajectoryMsg msg;
  bool msg_new = false;
  bool flying = !mission_mode;
  for (long k = 0; k <= steps; ++k) {
    const std::int64_t now = plant.time_ns();
    // Flight time (scenario: take-off at plant time 0), mission time (mission).
    const double t = hal::ns_to_s(now - preroll_ns);
    const bool frozen = freeze_from >= 0.0 && t >= freeze_from && t < freeze_to;
    if (k % per_state == 0) state_in.sample();
    if (!frozen) {
      // What a real-time runtime would read from the HAL at this instant.
      hal::StateMeasurement m;
      if (state_in.read_latest(m)) {
        sample_faults.apply(flying, t, m);
        step.observe(now, m);
      }
      if (k % per_ctrl == 0) {
        const flight::ControlOutput co = step.control(now, step.estimate());
        msg = co.msg;
        msg_new = true;
        const double prepare_s = step.prepare_control();
        if (co.msg.flight != 0) {
          const double ms = 1e3 * (co.tick.compute_s + prepare_s);
          if (compute_ms.size() < compute_ms.capacity()) compute_ms.push_back(ms);
          if (ms > opt.deadline_ms) ++deadline_misses;
        }
        run.status.control = co.status;
      }
      if (k % per_alloc == 0) {
        flight::AllocationInput in;
        in.trajectory = msg_new ? &msg : nullptr;
        if (mission_mode && t >= 0.0) {
          if (pending == nullptr) pending = cursor.next_due(t);
          if (pending != nullptr) in.op = &pending->command;
        }
        flight::AllocationOutput ao = step.allocate(now, in);
        msg_new = false;
        flying = ao.status.flying;
        if (ao.took_off) output.set_takeoff(ao.status.takeoff_ns);
        if (mission_mode) {
          if (pending != nullptr) {
            MissionEvent e;
            e.t_s = t;
            e.is_command = true;
            e.line = pending->line;
            e.command = pending->command;
            e.reply = ao.reply;
            record(e);
            pending = nullptr;
          }
          if (ao.status.flight_mode != last_mode) {
            MissionEvent e;
            e.t_s = t;
            e.mode = ao.status.flight_mode;
            e.cause = ao.status.mode_cause;
            record(e);
            last_mode = ao.status.flight_mode;
          }
          if (ao.log_valid) ao.log.t_s = t;  // mission time (a mission may fly several times)
          flown = flown || flying;
        }
        if (ao.log_valid) {
          flight::apply_truth(ao.log, truth_of(plant));
          run.log.push(ao.log);
        }
        run.status.alloc = ao.status;
        // A mission without --duration ends when it is done and the vehicle is down again.
        if (mission_mode && !opt.duration_s && cursor.done() && pending == nullptr && flown &&
            ao.status.flight_mode == flight::Mode::kDisarmed)
          break;
      }
    }
    if (k < steps) plant.step();
  }
  if (loop_hook) loop_hook(false, hook_ctx);

  // ---- report ----
  run.state_samples = run.status.alloc.samples_new;
  run.state_rejected = run.status.alloc.samples_withheld;
  run.faults_injected = sample_faults.injected();
  telemetry::RunMetrics& m = run.metrics;
  m.scenario = sc.name;
  m.controller = cname;
  m.disturbance = opt.disturbances ? "default" : "off";
  m.tilt_rate_limit_rad_s = vehicle.geometry.tilt_rate_limit_rad_s;
  telemetry::compute_tracking(run.log, run.n_units, m);
  m.compute_ms = telemetry::percentiles(compute_ms);
  m.deadline_misses = deadline_misses;
  m.state_samples_rejected = run.state_rejected;
  m.twist_nis_over_gate = run.status.alloc.observer.twist_over_gate;
  m.twist_nis_max = run.status.alloc.observer.twist_nis_max;
  m.nmpc_not_converged = run.status.control.counters.not_converged;
  m.nmpc_deadline_exits = run.status.control.counters.deadline_exits;
  return run;
}

}  // namespace omav::simrun
