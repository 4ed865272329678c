#pragma once
// The simulated OMAV: the true rigid body (eq. 4-5, RK4 at the physics rate), rotor-speed
// first-order lag and limits, tilt servos with lag and a slew-rate limit, the wrench computed
// from the actual rotor speeds and tilt angles through the true geometry (with optional model
// mismatch and CoM offset), external disturbances (constant world force, constant body
// torque, Ornstein-Uhlenbeck gusts, a force step, an attitude-dependent term: plant_params.hpp)
// and noisy pose/twist samples. Deterministic per seed.
// Optionally a ground (PlantParams::ground.enabled; contact model in ground.hpp); without it
// the vehicle flies in free space and falls through any height. step() is noexcept and
// allocation-free.
#include <array>
#include <random>

#include "hal/actuator_output.hpp"
#include "hal/state_input.hpp"
#include "sim_hal/plant/ground.hpp"
#include "sim_hal/plant/plant_params.hpp"

namespace omav::sim {

class Plant {
 public:
  explicit Plant(const PlantParams& p);

  /// Place the vehicle (at rest unless the state says otherwise) with actuators at hover.
  /// (For a start on the ground use reset_disarmed: at hover speed the net vertical force is
  /// zero up to rounding, so the vehicle neither rests firmly nor lifts.)
  void reset(const RigidBodyState& x0) noexcept;
  /// Place the vehicle (at rest unless the state says otherwise) with the rotors stopped, the
  /// tilts at their rest angles and the held command disarmed: the state of a vehicle waiting
  /// for `arm`. On the ground: reset_disarmed(ground_start_state(params().ground)) with
  /// ground.enabled set before construction.
  void reset_disarmed(const RigidBodyState& x0) noexcept;
  /// Latest actuator command (held until the next one).
  void set_command(const hal::ActuatorCommand& cmd) noexcept { cmd_ = cmd; }
  /// Advance by one physics step 1/physics_rate_hz.
  void step() noexcept;

  double time_s() const noexcept { return t_s_; }
  std::int64_t time_ns() const noexcept { return t_ns_; }
  const RigidBodyState& state() const noexcept { return x_; }
  /// In contact with the ground in the last step (ground.hpp: p⁺_z ≤ z_m), or, before the first
  /// step, placed at or below z_m. Always false with the ground disabled.
  bool on_ground() const noexcept { return on_ground_; }
  /// Noisy sample of the current state (pose and twist), stamped now.
  hal::StateMeasurement measure() noexcept;
  /// Sample of the exact state, stamped now, without sensor noise: the noise sequence is not
  /// touched (a frozen world's samples before take-off leave the flight's realisation as
  /// omav_sim's lock-step has it).
  hal::StateMeasurement measure_exact() noexcept;

  const Wrench& actuator_wrench_B() const noexcept { return w_act_; }  // about the true CoM
  const std::array<double, kMaxTiltUnits>& tilt_rad() const noexcept { return tilt_rad_; }
  const std::array<double, kMaxTiltUnits>& tilt_rate_rad_s() const noexcept { return tilt_rate_rad_s_; }
  const std::array<double, kMaxRotors>& rotor_speed_rad_s() const noexcept { return rotor_rad_s_; }
  /// The external disturbance acting now (constant + gust + step + tilt term), as the EKF
  /// models it (Δf in the world frame, Δτ in the body frame).
  Disturbance disturbance() const noexcept;
  const PlantParams& params() const noexcept { return p_; }
  const RigidBodyParams& true_body() const noexcept { return body_; }

 private:
  Wrench actuator_wrench() const noexcept;

  PlantParams p_;
  RigidBodyParams body_;        // true mass and inertia
  PlatformGeometry geom_;       // true geometry (CoM offset, k_f)
  double dt_s_;
  std::int64_t dt_ns_;
  double t_s_{0.0};
  std::int64_t t_ns_{0};
  std::uint32_t seq_{0};
  RigidBodyState x_;
  bool on_ground_{false};
  hal::ActuatorCommand cmd_;
  std::array<double, kMaxTiltUnits> tilt_rad_{};
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s_{};
  std::array<double, kMaxRotors> rotor_rad_s_{};
  Wrench w_act_;
  Vec3 gust_W_N_{Vec3::Zero()};
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace omav::sim
