#include "app/config/ekf_config.hpp"

namespace omav::config {

namespace {
constexpr double kDegToRad = 0.017453292519943295;
}  // namespace

DisturbanceEkfParams parse_ekf(const YamlNode& root) {
  const YamlNode e = root.child("ekf");
  DisturbanceEkfParams p;
  p.disturbance_time_constant_s = e.in_range("disturbance_time_constant_s", 0.01, 100.0);
  p.nominal_measurement_rate_hz = e.in_range("nominal_measurement_rate_hz", 1.0, 10000.0);
  p.gate_probability = e.in_range("gate_probability", 0.9, 0.999999999);
  p.gate_recovery_samples = e.integer("gate_recovery_samples", 1, 1000);
  p.max_measurement_age_s = e.positive("max_measurement_age_s");

  // Observer variant (issue 16): rigid_body is the paper's filter; actuator_lag adds the
  // rotor/servo lag to the process model and takes its own (faster) response knob. Both
  // blocks are validated whichever is selected.
  const std::string variant = e.one_of("observer", {"rigid_body", "actuator_lag"});
  const YamlNode a = e.child("actuator_lag");
  // Same plausible range as sim.rotor_time_constant_s (1 ms .. 1 s).
  const double tau_a = a.in_range("time_constant_s", 1e-3, 1.0);
  const double tau_d_lag = a.in_range("disturbance_time_constant_s", 0.01, 100.0);
  if (variant == "actuator_lag") {
    p.actuator_time_constant_s = tau_a;
    p.disturbance_time_constant_s = tau_d_lag;
  }

  const YamlNode q = e.child("process_noise");
  p.accel_noise_m_s2_rt_s = q.non_negative("accel_m_s2_rt_s");
  p.ang_accel_noise_rad_s2_rt_s = q.non_negative("ang_accel_rad_s2_rt_s");

  const YamlNode r = e.child("measurement_noise");
  p.position_std_m = r.positive("position_m");
  p.attitude_std_rad = r.in_range("attitude_deg", 1e-6, 90.0) * kDegToRad;
  p.velocity_std_m_s = r.positive("velocity_m_s");
  p.rate_std_rad_s = r.positive("rate_rad_s");

  const YamlNode i = e.child("initial_std");
  p.init_position_std_m = i.positive("position_m");
  p.init_velocity_std_m_s = i.positive("velocity_m_s");
  p.init_attitude_std_rad = i.in_range("attitude_deg", 1e-6, 180.0) * kDegToRad;
  p.init_rate_std_rad_s = i.positive("rate_rad_s");
  p.init_force_std_N = i.positive("force_N");
  p.init_torque_std_Nm = i.positive("torque_Nm");
  return p;
}

KeyField ekf_keys() {
  using namespace keys;
  return key("ekf", mapping({value("disturbance_time_constant_s"), value("nominal_measurement_rate_hz"),
                             value("gate_probability"), value("gate_recovery_samples"),
                             value("max_measurement_age_s"), value("observer"),
                             key("actuator_lag", mapping({value("time_constant_s"),
                                                          value("disturbance_time_constant_s")})),
                             key("process_noise", mapping({value("accel_m_s2_rt_s"), value("ang_accel_rad_s2_rt_s")})),
                             key("measurement_noise", mapping({value("position_m"), value("attitude_deg"),
                                                               value("velocity_m_s"), value("rate_rad_s")})),
                             key("initial_std", mapping({value("position_m"), value("velocity_m_s"),
                                                         value("attitude_deg"), value("rate_rad_s"),
                                                         value("force_N"), value("torque_Nm")}))}));
}

}  // namespace omav::config
