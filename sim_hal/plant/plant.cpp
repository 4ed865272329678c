#include "sim_hal/plant/plant.hpp"

#include <cmath>

#include "core/allocation/allocator.hpp"

namespace omav::sim {

Plant::Plant(const PlantParams& p)
    : p_(p),
      body_(p.body),
      geom_(p.geometry),
      dt_s_(1.0 / p.physics_rate_hz),
      dt_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.physics_rate_hz))),
      rng_(p.seed) {
  body_.mass_kg *= p.mismatch.mass_scale;
  body_.J_B_kg_m2 *= p.mismatch.inertia_scale;
  geom_.rotor.thrust_coeff_N_s2 *= p.mismatch.thrust_coeff_scale;
  geom_.rotor.drag_coeff_Nm_s2 *= p.mismatch.thrust_coeff_scale;
  for (int i = 0; i < geom_.n_units; ++i)
    geom_.units[static_cast<std::size_t>(i)].position_B_m -= p.mismatch.com_offset_B_m;
  reset(RigidBodyState{});
}

void Plant::reset(const RigidBodyState& x0) noexcept {
  x_ = x0;
  t_s_ = 0.0;
  t_ns_ = 0;
  gust_W_N_.setZero();
  // Actuators start where a hover allocation of the true vehicle would put them, so the
  // first instants are not a drop.
  const double T_rotor = body_.mass_kg * body_.gravity_m_s2 / geom_.n_rotors();
  const double w_hover = std::sqrt(T_rotor / geom_.rotor.thrust_coeff_N_s2);
  for (int i = 0; i < geom_.n_units; ++i) {
    const auto& u = geom_.units[static_cast<std::size_t>(i)];
    tilt_rad_[static_cast<std::size_t>(i)] = u.tilt_locked ? u.locked_angle_rad : 0.0;
    tilt_rate_rad_s_[static_cast<std::size_t>(i)] = 0.0;
  }
  for (int k = 0; k < geom_.n_rotors(); ++k) rotor_rad_s_[static_cast<std::size_t>(k)] = w_hover;
  cmd_ = hal::ActuatorCommand{};
  cmd_.armed = true;
  cmd_.n_units = geom_.n_units;
  cmd_.n_rotors = geom_.n_rotors();
  cmd_.tilt_rad = tilt_rad_;
  cmd_.rotor_speed_rad_s = rotor_rad_s_;
  w_act_ = actuator_wrench();
  on_ground_ = p_.ground.enabled && x_.p_W_m.z() <= p_.ground.z_m;
}

void Plant::reset_disarmed(const RigidBodyState& x0) noexcept {
  reset(x0);
  rotor_rad_s_.fill(0.0);
  cmd_.armed = false;
  cmd_.rotor_speed_rad_s = rotor_rad_s_;
  w_act_ = actuator_wrench();
}

Wrench Plant::actuator_wrench() const noexcept {
  return Allocator::forward(geom_, tilt_rad_.data(), rotor_rad_s_.data());
}

Disturbance Plant::disturbance() const noexcept {
  // Constant + gust + step (world force), constant (body torque), plus the attitude-dependent
  // term of plant_params.hpp: Δf_B = (1 − cos γ) F_B rotated into the world, Δτ_B = (1 − cos γ) T_B.
  const double k = tilt_factor(x_.q_WB);
  Vec3 f_W = p_.force_disturbance_W_N + gust_W_N_ + x_.q_WB * (k * p_.tilt.force_B_N);
  if (t_s_ >= p_.step.time_s) f_W += p_.step.force_W_N;
  return {f_W, p_.torque_disturbance_B_Nm + k * p_.tilt.torque_B_Nm};
}

void Plant::step() noexcept {
  const double dt = dt_s_;
  // Rotors: first-order lag towards the command (zero when disarmed), clamped to limits.
  const double a_rot = 1.0 - std::exp(-dt / p_.rotor_time_constant_s);
  for (int k = 0; k < geom_.n_rotors(); ++k) {
    const auto kk = static_cast<std::size_t>(k);
    double target = cmd_.armed ? cmd_.rotor_speed_rad_s[kk] : 0.0;
    if (!std::isfinite(target)) target = 0.0;
    target = std::min(std::max(target, 0.0), geom_.rotor.speed_max_rad_s);
    rotor_rad_s_[kk] += a_rot * (target - rotor_rad_s_[kk]);
  }
  // Servos: first-order lag with a slew-rate limit.
  const double a_srv = 1.0 - std::exp(-dt / p_.servo_time_constant_s);
  const double rate_max = geom_.tilt_rate_limit_rad_s;
  for (int i = 0; i < geom_.n_units; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    if (geom_.units[ii].tilt_locked) continue;
    const double target = std::isfinite(cmd_.tilt_rad[ii]) ? cmd_.tilt_rad[ii] : tilt_rad_[ii];
    double rate = a_srv * (target - tilt_rad_[ii]) / dt;
    if (rate_max > 0.0) rate = std::min(std::max(rate, -rate_max), rate_max);
    tilt_rad_[ii] += rate * dt;
    tilt_rate_rad_s_[ii] = rate;
  }
  w_act_ = actuator_wrench();

  // Gusts: Ornstein-Uhlenbeck per world axis, exact discretisation.
  if (p_.gust.std_N > 0.0) {
    const double phi = std::exp(-dt / p_.gust.time_constant_s);
    const double s = p_.gust.std_N * std::sqrt(1.0 - phi * phi);
    for (int k = 0; k < 3; ++k) gust_W_N_(k) = phi * gust_W_N_(k) + s * normal_(rng_);
  }

  if (p_.ground.enabled) {
    const RigidBodyState before = x_;
    const Disturbance d = disturbance();
    x_ = rigid_body_rk4(body_, before, w_act_, d, dt);
    const double F_z = net_vertical_force_W_N(body_, before.q_WB, w_act_.f_B_N, d.df_W_N);
    on_ground_ = apply_ground_contact(p_.ground.z_m, before, F_z, x_);
  } else {
    x_ = rigid_body_rk4(body_, x_, w_act_, disturbance(), dt);  // free space (bit-identical to no ground)
  }
  t_ns_ += dt_ns_;
  t_s_ = static_cast<double>(t_ns_) * 1e-9;
}

hal::StateMeasurement Plant::measure() noexcept {
  hal::StateMeasurement m;
  m.stamp_ns = t_ns_;
  m.seq = ++seq_;
  m.valid = true;
  m.x = x_;
  const SensorNoise& n = p_.noise;
  auto noise3 = [&](double s) { return Vec3(s * normal_(rng_), s * normal_(rng_), s * normal_(rng_)); };
  m.x.p_W_m += noise3(n.position_m);
  m.x.q_WB = (x_.q_WB * quat_exp(noise3(n.attitude_rad))).normalized();
  m.x.v_B_m_s += noise3(n.velocity_m_s);
  m.x.w_B_rad_s += noise3(n.rate_rad_s);
  return m;
}

hal::StateMeasurement Plant::measure_exact() noexcept {
  hal::StateMeasurement m;
  m.stamp_ns = t_ns_;
  m.seq = ++seq_;
  m.valid = true;
  m.x = x_;
  return m;
}

}  // namespace omav::sim
