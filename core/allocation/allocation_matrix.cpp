#include "core/allocation/allocation_matrix.hpp"

namespace omav {

Vec3 unit_thrust_direction(const TiltUnit& u, double alpha_rad) noexcept {
  const Vec3 l = u.tilt_axis_B.cross(u.thrust_dir0_B);
  return std::cos(alpha_rad) * u.thrust_dir0_B + std::sin(alpha_rad) * l;
}

double reaction_torque_factor(const TiltUnit& u, const RotorModel& rotor) noexcept {
  int spin_sum = 0;
  for (int j = 0; j < u.rotors; ++j) spin_sum += u.spin[static_cast<std::size_t>(j)];
  return -(rotor.drag_coeff_Nm_s2 / rotor.thrust_coeff_N_s2) * static_cast<double>(spin_sum) /
         static_cast<double>(u.rotors);
}

int allocation_columns(const PlatformGeometry& g) noexcept {
  int c = 0;
  for (int i = 0; i < g.n_units; ++i) c += g.units[static_cast<std::size_t>(i)].tilt_locked ? 1 : 2;
  return c;
}

AllocMatrix allocation_matrix(const PlatformGeometry& g) {
  AllocMatrix A(6, allocation_columns(g));
  int c = 0;
  auto column = [&](const TiltUnit& u, const Vec3& dir, double kappa) {
    A.col(c).head<3>() = dir;                                        // force
    A.col(c).tail<3>() = u.position_B_m.cross(dir) + kappa * dir;    // torque (eq. 6)
    ++c;
  };
  for (int i = 0; i < g.n_units; ++i) {
    const TiltUnit& u = g.units[static_cast<std::size_t>(i)];
    const double kappa = reaction_torque_factor(u, g.rotor);
    if (u.tilt_locked) {
      column(u, unit_thrust_direction(u, u.locked_angle_rad), kappa);
    } else {
      column(u, u.tilt_axis_B.cross(u.thrust_dir0_B), kappa);  // f_l
      column(u, u.thrust_dir0_B, kappa);                       // f_v
    }
  }
  return A;
}

}  // namespace omav
