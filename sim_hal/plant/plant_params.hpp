#pragma once
// Every number of the simulated plant (all from the `sim:` section of the config).
#include <cstdint>

#include "core/allocation/platform_geometry.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::sim {

struct ModelMismatch {
  double mass_scale{1.0};          // plant mass = scale × controller model mass
  double inertia_scale{1.0};       // plant inertia = scale × controller model inertia
  double thrust_coeff_scale{1.0};  // plant k_f (and k_m) = scale × model
  Vec3 com_offset_B_m{Vec3::Zero()};  // true CoM relative to the model's CoM
};

struct GustParams {
  double std_N{0.0};               // stationary 1σ of each world-force component
  double time_constant_s{1.0};     // Ornstein-Uhlenbeck correlation time
};

/// Attitude-dependent disturbance (issue 16): rotor–airframe interference and airframe
/// aerodynamics that grow as the vehicle tilts away from level. With γ the angle between the
/// body z axis and the world z axis (cos γ = e_zᵀ R_WB e_z, 1 level, 0 at 90° of tilt, −1
/// upside down), the plant adds, in the body frame,
///   Δf_B = (1 − cos γ) F_B,   Δτ_B = (1 − cos γ) T_B,
/// i.e. F_B and T_B at 90° of tilt, twice that inverted, zero level.
struct TiltDisturbance {
  Vec3 force_B_N{Vec3::Zero()};    // F_B  (sim.disturbance.tilt_force_B_N)
  Vec3 torque_B_Nm{Vec3::Zero()};  // T_B  (sim.disturbance.tilt_torque_B_Nm)
};

/// A step of the world force at step_time_s (plant time; sim.disturbance.step_*): the test
/// input of the observer's settling time.
struct ForceStep {
  double time_s{0.0};
  Vec3 force_W_N{Vec3::Zero()};
};

/// (1 − cos γ) of TiltDisturbance for attitude q_WB.
inline double tilt_factor(const Quat& q_WB) noexcept {
  return 1.0 - (q_WB * Vec3::UnitZ()).z();
}

struct SensorNoise {
  double position_m{0.0};
  double attitude_rad{0.0};
  double velocity_m_s{0.0};
  double rate_rad_s{0.0};
};

/// A flat, level ground (the contact model is in ground.hpp). The CoM, the vehicle's reference
/// point, rests at world height z_m on it: z_m includes the landing-gear height (CoM above the
/// feet), it is not the height of the ground surface itself.
struct GroundParams {
  bool enabled{false};        // set by the composer for runs that start on the ground; not a config key
  double z_m{0.0};            // world z of the CoM when landed   (sim.ground.z_m)
  double start_x_m{0.0};      // ground start of the CoM, world x  (sim.ground.start_x_m)
  double start_y_m{0.0};      // ground start of the CoM, world y  (sim.ground.start_y_m)
  double start_yaw_rad{0.0};  // ground start heading about +z_W  (sim.ground.start_yaw_rad)
};

struct PlantParams {
  RigidBodyParams body;            // the controller's model; the plant applies `mismatch`
  PlatformGeometry geometry;       // the controller's geometry; the plant applies `mismatch`
  ModelMismatch mismatch;
  Vec3 force_disturbance_W_N{Vec3::Zero()};
  Vec3 torque_disturbance_B_Nm{Vec3::Zero()};
  GustParams gust;
  TiltDisturbance tilt;
  ForceStep step;
  SensorNoise noise;
  GroundParams ground;                  // off by default: the vehicle flies in free space
  double rotor_time_constant_s{0.02};   // first-order lag of rotor speed
  double servo_time_constant_s{0.02};   // first-order lag of the tilt servo, then rate limit
  double physics_rate_hz{1000.0};
  double state_rate_hz{200.0};          // rate at which the state input delivers samples
  std::uint64_t seed{1};
};

}  // namespace omav::sim
