#include "app/config/sim_config.hpp"

namespace omav::config {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

sim::PlantParams parse_sim(const YamlNode& root, const VehicleConfig& vehicle, bool disturbances) {
  const YamlNode s = root.child("sim");
  sim::PlantParams p;
  p.body = vehicle.body;
  p.geometry = vehicle.geometry;
  p.physics_rate_hz = s.in_range("physics_rate_hz", 100.0, 100000.0);
  p.state_rate_hz = s.in_range("state_rate_hz", 1.0, p.physics_rate_hz);
  // Motor + ESC and servo first-order lags: 5..100 ms on real propellers and servos; outside
  // [1 ms, 1 s] it is a unit slip (ms typed as s) or an actuator that cannot fly a vehicle.
  p.rotor_time_constant_s = s.in_range("rotor_time_constant_s", 1e-3, 1.0);
  p.servo_time_constant_s = s.in_range("servo_time_constant_s", 1e-3, 1.0);
  p.seed = static_cast<std::uint64_t>(s.integer("seed", 0, 2147483647));
  const YamlNode n = s.child("noise");
  p.noise.position_m = n.non_negative("position_m");
  p.noise.attitude_rad = n.non_negative("attitude_deg") * 3.14159265358979323846 / 180.0;
  p.noise.velocity_m_s = n.non_negative("velocity_m_s");
  p.noise.rate_rad_s = n.non_negative("rate_rad_s");
  // The ground (used only where the composer enables it: runs that start landed). z_m is the
  // CoM's height when landed; 1 km bounds a world origin near the field (a lost exponent or
  // mm as m fails).
  const YamlNode g = s.child("ground");
  p.ground.z_m = g.in_range("z_m", -1000.0, 1000.0);
  p.ground.start_x_m = g.in_range("start_x_m", -1000.0, 1000.0);
  p.ground.start_y_m = g.in_range("start_y_m", -1000.0, 1000.0);
  p.ground.start_yaw_rad = g.in_range("start_yaw_rad", -2.0 * kPi, 2.0 * kPi);

  // Parsed (and validated) whether or not they are used.
  const YamlNode d = s.child("disturbance");
  const Vec3 f = d.vec3("force_W_N");
  const Vec3 t = d.vec3("torque_B_Nm");
  const double gust_std = d.non_negative("gust_std_N");
  const double gust_tc = d.positive("gust_time_constant_s");
  // Plant / model mismatch: a model off by more than 2x is a different vehicle, not a mismatch.
  const double mass_scale = d.in_range("mass_scale", 0.5, 2.0);
  const double inertia_scale = d.in_range("inertia_scale", 0.5, 2.0);
  const double kf_scale = d.in_range("thrust_coeff_scale", 0.5, 2.0);
  const Vec3 com = d.vec3("com_offset_m");
  const Vec3 tilt_f = d.vec3("tilt_force_B_N");
  const Vec3 tilt_t = d.vec3("tilt_torque_B_Nm");
  const double step_t = d.non_negative("step_time_s");
  const Vec3 step_f = d.vec3("step_force_W_N");
  p.gust.time_constant_s = gust_tc;
  if (disturbances) {
    p.force_disturbance_W_N = f;
    p.torque_disturbance_B_Nm = t;
    p.gust.std_N = gust_std;
    p.mismatch.mass_scale = mass_scale;
    p.mismatch.inertia_scale = inertia_scale;
    p.mismatch.thrust_coeff_scale = kf_scale;
    p.mismatch.com_offset_B_m = com;
    p.tilt.force_B_N = tilt_f;
    p.tilt.torque_B_Nm = tilt_t;
    p.step.time_s = step_t;
    p.step.force_W_N = step_f;
  }
  return p;
}

KeyField sim_keys() {
  using namespace keys;
  return key("sim",
             mapping({value("physics_rate_hz"), value("state_rate_hz"), value("rotor_time_constant_s"),
                      value("servo_time_constant_s"), value("seed"),
                      key("noise", mapping({value("position_m"), value("attitude_deg"), value("velocity_m_s"),
                                            value("rate_rad_s")})),
                      key("ground", mapping({value("z_m"), value("start_x_m"), value("start_y_m"),
                                             value("start_yaw_rad")})),
                      key("disturbance", mapping({value("force_W_N"), value("torque_B_Nm"), value("gust_std_N"),
                                                  value("gust_time_constant_s"), value("mass_scale"),
                                                  value("inertia_scale"), value("thrust_coeff_scale"),
                                                  value("com_offset_m"), value("tilt_force_B_N"),
                                                  value("tilt_torque_B_Nm"), value("step_time_s"),
                                                  value("step_force_W_N")}))}));
}

}  // namespace omav::config
