#pragma once
// Platform geometry of a tilt-rotor OMAV: n tilt units, each a group of rotors (a coaxial
// pair on the paper's dodecacopter) that rotates about its arm axis. The geometry yields the
// constant allocation matrix A of paper eq. (6). Capacities are compile-time so that every
// buffer is fixed-size.
#include <array>
#include <cstdint>

#include "core/math/quaternion.hpp"

namespace omav {

inline constexpr int kMaxTiltUnits = 8;
inline constexpr int kMaxRotorsPerUnit = 2;
inline constexpr int kMaxRotors = kMaxTiltUnits * kMaxRotorsPerUnit;

struct TiltUnit {
  Vec3 position_B_m{Vec3::Zero()};     // rotor-group centre relative to the CoM, body frame
  Vec3 tilt_axis_B{Vec3::UnitX()};     // unit axis the group rotates about (the arm axis)
  Vec3 thrust_dir0_B{Vec3::UnitZ()};   // unit thrust direction at zero tilt, ⟂ tilt_axis_B
  int rotors{2};                        // rotors in the group
  // Spin direction of each rotor: +1 counter-clockwise seen from above along the thrust
  // direction (reaction torque −k_drag·ω² about it), −1 clockwise.
  std::array<int, kMaxRotorsPerUnit> spin{{1, -1}};
  bool tilt_locked{false};              // fixed-rotor unit: α stays at locked_angle_rad
  double locked_angle_rad{0.0};
};

struct RotorModel {
  double thrust_coeff_N_s2{1e-5};       // thrust = k_f ω²   [N/(rad/s)²]
  double drag_coeff_Nm_s2{1.6e-7};      // reaction torque = k_m ω² [N·m/(rad/s)²]
  double speed_min_rad_s{0.0};          // idle speed while armed
  double speed_max_rad_s{1000.0};
};

struct PlatformGeometry {
  int n_units{0};
  std::array<TiltUnit, kMaxTiltUnits> units{};
  RotorModel rotor;
  double tilt_rate_limit_rad_s{3.0};    // servo slew-rate limit
  int n_rotors() const noexcept {
    int n = 0;
    for (int i = 0; i < n_units; ++i) n += units[static_cast<std::size_t>(i)].rotors;
    return n;
  }
};

}  // namespace omav
