#include "app/config/sim_config.hpp"

namespace omav::config {

sim::PlantParams parse_sim(const YamlNode& root, const VehicleConfig& vehicle, bool disturbances) {
  const YamlNode s = root.child("sim");
  sim::PlantParams p;
  p.body = vehicle.body;
  p.geometry = vehicle.geometry;
  p.physics_rate_hz = s.in_range("physics_rate_hz", 100.0, 100000.0);
  p.state_rate_hz = s.in_range("state_rate_hz", 1.0, p.physics_rate_hz);
  p.rotor_time_constant_s = s.positive("rotor_time_constant_s");
  p.servo_time_constant_s = s.positive("servo_time_constant_s");
  p.seed = static_cast<std::uint64_t>(s.integer("seed", 0, 2147483647));
  const YamlNode n = s.child("noise");
  p.noise.position_m = n.non_negative("position_m");
  p.noise.attitude_rad = n.non_negative("attitude_deg") * 3.14159265358979323846 / 180.0;
  p.noise.velocity_m_s = n.non_negative("velocity_m_s");
  p.noise.rate_rad_s = n.non_negative("rate_rad_s");

  // Parsed (and validated) whether or not they are used.
  const YamlNode d = s.child("disturbance");
  const Vec3 f = d.vec3("force_W_N");
  const Vec3 t = d.vec3("torque_B_Nm");
  const double gust_std = d.non_negative("gust_std_N");
  const double gust_tc = d.positive("gust_time_constant_s");
  const double mass_scale = d.positive("mass_scale");
  const double inertia_scale = d.positive("inertia_scale");
  const double kf_scale = d.positive("thrust_coeff_scale");
  const Vec3 com = d.vec3("com_offset_m");
  p.gust.time_constant_s = gust_tc;
  if (disturbances) {
    p.force_disturbance_W_N = f;
    p.torque_disturbance_B_Nm = t;
    p.gust.std_N = gust_std;
    p.mismatch.mass_scale = mass_scale;
    p.mismatch.inertia_scale = inertia_scale;
    p.mismatch.thrust_coeff_scale = kf_scale;
    p.mismatch.com_offset_B_m = com;
  }
  return p;
}

}  // namespace omav::config
