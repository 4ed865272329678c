#pragma once
// Geometry generator for radial tilt-rotor platforms like the paper's dodecacopter: n arms
// evenly spaced in the body x-y plane, each carrying a rotor group that tilts about the arm
// axis, thrust along +z_B at zero tilt. Start-up only.
#include <array>

#include "core/allocation/platform_geometry.hpp"

namespace omav {

struct RadialLayout {
  int arms{6};
  double arm_length_m{0.3};
  double first_arm_angle_rad{0.0};      // azimuth of arm 0 from +x_B, counter-clockwise
  int rotors_per_unit{2};
  std::array<int, kMaxRotorsPerUnit> spin{{1, -1}};
  bool alternate_spin{false};           // flip spins on every other arm (single-rotor units)
  bool tilt_locked{false};              // fixed-rotor platform
  std::array<double, kMaxTiltUnits> locked_angle_rad{};  // per arm, when tilt_locked
};

inline PlatformGeometry radial_geometry(const RadialLayout& L, const RotorModel& rotor,
                                        double tilt_rate_limit_rad_s) {
  PlatformGeometry g;
  g.n_units = L.arms;
  g.rotor = rotor;
  g.tilt_rate_limit_rad_s = tilt_rate_limit_rad_s;
  for (int i = 0; i < L.arms; ++i) {
    const double az = L.first_arm_angle_rad + 2.0 * 3.14159265358979323846 * i / L.arms;
    TiltUnit& u = g.units[static_cast<std::size_t>(i)];
    u.tilt_axis_B = Vec3(std::cos(az), std::sin(az), 0.0);
    u.position_B_m = L.arm_length_m * u.tilt_axis_B;
    u.thrust_dir0_B = Vec3::UnitZ();
    u.rotors = L.rotors_per_unit;
    u.spin = L.spin;
    if (L.alternate_spin && (i % 2 == 1))
      for (auto& s : u.spin) s = -s;
    u.tilt_locked = L.tilt_locked;
    u.locked_angle_rad = L.locked_angle_rad[static_cast<std::size_t>(i)];
  }
  return g;
}

}  // namespace omav
