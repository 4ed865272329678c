#include "app/omav_sim/sim_runner.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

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
#include "app/trajectory/trajectory_scenario.hpp"
#include "app/runtime/rt_clock.hpp"
#include "core/control/pd_controller.hpp"
#include "core/reference/state_on_reference.hpp"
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
}  // namespace

SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool, void*), void* hook_ctx) {
  // ---- configure (parse, allocate, validate) ----
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  sim::PlantParams pp = config::parse_sim(root, vehicle, opt.disturbances);
  if (opt.seed) pp.seed = *opt.seed;
  config::Scenario sc = opt.trajectory.empty() ? config::parse_scenario(root, opt.scenario)
                                               : trajectory::load_trajectory_scenario(root, opt.trajectory);
  const double duration = opt.duration_s ? *opt.duration_s : sc.duration_s;
  if (!std::isfinite(duration) || !(duration > 0.0) || duration > 1e6)
    throw std::invalid_argument("duration must be finite, > 0 s and <= 1e6 s");

  const std::string cname = opt.controller.empty() ? flight::default_controller_name() : opt.controller;
  flight::ControllerStack stack = flight::make_controller(cname, {root, vehicle});
  faults::FailingController controller(*stack.controller, opt.faults.nmpc_fail_at_s);
  PdController pd(vehicle.body, config::parse_pd(root), vehicle.limits);

  sim::Plant plant(pp);
  sim::SimActuatorOutput plant_output(plant);
  faults::FaultyOutput output(plant_output, opt.faults.actuator_error_at_s);
  sim::SimStateInput state_in(plant);
  Allocator allocator(vehicle.geometry);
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
  flight::FlightParts parts;
  parts.controller = &controller;
  parts.observer = stack.observer.get();
  parts.pd = &pd;
  parts.allocator = &allocator;
  parts.reference = sc.reference.get();
  parts.output = &output;
  parts.stopwatch = &runtime::monotonic_clock();  // compute times for the metrics only
  flight::FlightStep step(fp, parts);

  // Start on the reference at rest, actuators at hover.
  SimRun run;
  const RigidBodyState x0 = state_on_reference(sc.reference->evaluate(0.0));
  plant.reset(x0);

  const long steps = std::lround(duration * pp.physics_rate_hz);
  run.n_units = vehicle.geometry.n_units;
  run.n_rotors = vehicle.geometry.n_rotors();
  run.log = telemetry::RunLog(static_cast<std::size_t>(steps / per_alloc + 2));
  std::vector<double> compute_ms;
  compute_ms.reserve(static_cast<std::size_t>(steps / per_ctrl + 2));
  std::uint64_t deadline_misses = 0;
  const std::int64_t alloc_ns = hal::s_to_ns(fp.allocation_period_s);
  const double freeze_from = opt.faults.cpu_freeze_at_s;
  const double freeze_to = freeze_from + opt.faults.cpu_freeze_ms * 1e-3;

  // ---- run ----
  if (loop_hook) loop_hook(true, hook_ctx);
  {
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
  bool flying = true;
  for (long k = 0; k <= steps; ++k) {
    const std::int64_t now = plant.time_ns();
    const double t = hal::ns_to_s(now);  // flight time (take-off at plant time 0)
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
        flight::AllocationOutput ao = step.allocate(now, in);
        msg_new = false;
        flying = ao.status.flying;
        if (ao.log_valid) {
          flight::apply_truth(ao.log, truth_of(plant));
          run.log.push(ao.log);
        }
        run.status.alloc = ao.status;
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
  return run;
}

}  // namespace omav::simrun
