#include "app/omav_sim/sim_runner.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "app/config/scenario_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/flight/allocation_task.hpp"
#include "app/flight/control_task.hpp"
#include "app/compose/controller_factory.hpp"
#include "app/flight/gated_state_input.hpp"
#include "sim_hal/sim_hal_adapters.hpp"
#include "core/reference/state_on_reference.hpp"

namespace omav::simrun {

namespace {
long divisor(double base_hz, double rate_hz, const char* what) {
  const double d = base_hz / rate_hz;
  const long n = std::lround(d);
  if (n < 1 || std::abs(d - static_cast<double>(n)) > 1e-9)
    throw std::invalid_argument(std::string(what) + " must divide the physics rate");
  return n;
}
}  // namespace

StateFault parse_fault(const std::string& spec) {
  const auto at = spec.find('@');
  if (at == std::string::npos) throw std::invalid_argument("fault '" + spec + "': expected KIND@T[:MAGNITUDE]");
  const std::string kind = spec.substr(0, at);
  const std::string rest = spec.substr(at + 1);
  const auto colon = rest.find(':');
  StateFault f;
  try {
    f.t_s = std::stod(rest.substr(0, colon));
    if (colon != std::string::npos) f.magnitude = std::stod(rest.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("fault '" + spec + "': expected numbers in KIND@T[:MAGNITUDE]");
  }
  if (kind == "nan") f.kind = StateFault::Kind::kNaN;
  else if (kind == "jump") f.kind = StateFault::Kind::kPositionJump;
  else if (kind == "attitude") f.kind = StateFault::Kind::kAttitudeJump;
  else throw std::invalid_argument("fault '" + spec + "': kind must be nan, jump or attitude");
  if (f.kind != StateFault::Kind::kNaN && colon == std::string::npos)
    throw std::invalid_argument("fault '" + spec + "': " + kind + " needs a magnitude (KIND@T:MAGNITUDE)");
  return f;
}

SimRun run_simulation(const config::YamlNode& root, const SimOptions& opt,
                      void (*loop_hook)(bool, void*), void* hook_ctx) {
  // ---- configure (parse, allocate, validate) ----
  const config::VehicleConfig vehicle = config::parse_vehicle(root);
  sim::PlantParams pp = config::parse_sim(root, vehicle, opt.disturbances);
  if (opt.seed) pp.seed = *opt.seed;
  config::Scenario sc = config::parse_scenario(root, opt.scenario);
  const double duration = opt.duration_s ? *opt.duration_s : sc.duration_s;
  if (!(duration > 0.0)) throw std::invalid_argument("duration must be positive");

  const std::string cname = opt.controller.empty() ? flight::default_controller_name() : opt.controller;
  flight::ControllerStack stack = flight::make_controller(cname, {root, vehicle});

  sim::Plant plant(pp);
  sim::SimActuatorOutput output(plant);
  sim::SimStateInput state_in(plant);
  Allocator allocator(vehicle.geometry);

  const long per_state = divisor(pp.physics_rate_hz, pp.state_rate_hz, "sim.state_rate_hz");
  const long per_ctrl = divisor(pp.physics_rate_hz, opt.control_rate_hz, "control rate");
  const long per_alloc = divisor(pp.physics_rate_hz, opt.allocation_rate_hz, "allocation rate");
  const double alloc_dt = 1.0 / opt.allocation_rate_hz;

  flight::ControlTaskParams cp;
  cp.period_s = 1.0 / opt.control_rate_hz;
  cp.max_state_age_s = 3.0 * cp.period_s;
  cp.model = vehicle.body;
  // The controller reads the samples the observer accepted (all of them without observer).
  flight::GatedStateInput gated;
  flight::ControlTask control(*stack.controller, *sc.reference, gated, cp);
  std::vector<StateFault> faults = opt.faults;
  std::vector<bool> fault_done(faults.size(), false);
  flight::AllocationTask alloc_task(allocator, output, alloc_dt);

  // Start on the reference at rest, actuators at hover.
  SimRun run;
  const RigidBodyState x0 = state_on_reference(sc.reference->evaluate(0.0));
  plant.reset(x0);
  if (stack.observer) stack.observer->reset(x0);

  const long steps = std::lround(duration * pp.physics_rate_hz);
  run.n_units = vehicle.geometry.n_units;
  run.n_rotors = vehicle.geometry.n_rotors();
  run.log = telemetry::RunLog(static_cast<std::size_t>(steps / per_alloc + 2));
  std::vector<double> compute_ms;
  compute_ms.reserve(static_cast<std::size_t>(steps / per_ctrl + 2));
  std::uint64_t deadline_misses = 0;

  WrenchTrajectory traj;
  Disturbance d_hat;
  std::uint8_t last_status = 0;

  // ---- run ----
  if (loop_hook) loop_hook(true, hook_ctx);
  for (long k = 0; k <= steps; ++k) {
    const std::int64_t now = plant.time_ns();
    if (k % per_state == 0) {
      state_in.sample();
      hal::StateMeasurement m;
      state_in.read_latest(m);
      for (std::size_t i = 0; i < faults.size(); ++i) {
        if (fault_done[i] || static_cast<double>(now) * 1e-9 < faults[i].t_s) continue;
        fault_done[i] = true;
        ++run.faults_injected;
        switch (faults[i].kind) {
          case StateFault::Kind::kNaN: m.x.p_W_m.x() = std::numeric_limits<double>::quiet_NaN(); break;
          case StateFault::Kind::kPositionJump: m.x.p_W_m.x() += faults[i].magnitude; break;
          case StateFault::Kind::kAttitudeJump:
            m.x.q_WB = m.x.q_WB * quat_exp(Vec3(faults[i].magnitude * M_PI / 180.0, 0.0, 0.0));
            break;
        }
      }
      ++run.state_samples;
      gated.offer(m, stack.observer.get());
    }
    if (k % per_ctrl == 0) {
      if (stack.observer) d_hat = stack.observer->estimate();
      const flight::ControlTickResult cr = control.step(now, d_hat, traj);
      const double ms = 1e3 * (cr.compute_s + cr.prepare_s);
      if (compute_ms.size() < compute_ms.capacity()) compute_ms.push_back(ms);
      if (ms > opt.deadline_ms) ++deadline_misses;
      last_status = static_cast<std::uint8_t>(cr.status);
    }
    if (k % per_alloc == 0) {
      const flight::AllocationTickResult ar = alloc_task.step(now, traj, true);
      if (stack.observer) stack.observer->predict(ar.alloc.wrench_achieved, alloc_dt);

      telemetry::LogSample s;
      const double t = static_cast<double>(now) * 1e-9;
      const ReferencePoint r = sc.reference->evaluate(t);
      const RigidBodyState& x = plant.state();
      s.t_s = t;
      s.p_ref_W_m = r.p_W_m;
      s.euler_ref_rad = euler_zyx(r.q_WB);
      s.p_W_m = x.p_W_m;
      s.euler_rad = euler_zyx(x.q_WB);
      s.v_ref_W_m_s = r.v_W_m_s;
      s.v_W_m_s = x.v_W_m_s();
      s.w_ref_B_rad_s = r.w_B_rad_s;
      s.w_B_rad_s = x.w_B_rad_s;
      s.wrench_cmd = ar.w_cmd.stacked();
      const double tau = t - traj.t0_s;
      s.wrench_rate_cmd = (traj.valid && tau >= 0.0 && tau <= traj.segment_s) ? traj.wdot : Vec6::Zero();
      s.disturbance_hat << d_hat.df_W_N, d_hat.dtau_B_Nm;
      const Disturbance dt = plant.disturbance();
      s.disturbance_true << dt.df_W_N, dt.dtau_B_Nm;
      s.rotor_speed_rad_s = ar.cmd.rotor_speed_rad_s;
      s.tilt_cmd_rad = ar.cmd.tilt_rad;
      s.tilt_rad = plant.tilt_rad();
      s.tilt_rate_eq8_rad_s = ar.alloc.tilt_rate_rad_s;
      s.tilt_rate_rad_s = plant.tilt_rate_rad_s();
      s.tilt_cmd_rate_rad_s = ar.tilt_step_rate_rad_s;
      s.saturated = ar.alloc.saturated;
      s.controller_status = last_status;
      run.log.push(s);
    }
    if (k < steps) plant.step();
  }
  if (loop_hook) loop_hook(false, hook_ctx);

  // ---- report ----
  telemetry::RunMetrics& m = run.metrics;
  m.scenario = opt.scenario;
  m.controller = cname;
  m.disturbance = opt.disturbances ? "default" : "off";
  m.tilt_rate_limit_rad_s = vehicle.geometry.tilt_rate_limit_rad_s;
  telemetry::compute_tracking(run.log, run.n_units, m);
  m.compute_ms = telemetry::percentiles(compute_ms);
  m.deadline_misses = deadline_misses;
  m.state_samples_rejected = gated.rejected();
  run.state_rejected = gated.rejected();
  return run;
}

}  // namespace omav::simrun
