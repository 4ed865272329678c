#include "app/config/vehicle_config.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"

namespace omav::config {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::array<int, kMaxRotorsPerUnit> parse_spin(const YamlNode& n, const std::string& key, int rotors) {
  const auto v = n.numbers(key, static_cast<std::size_t>(rotors), -1.0);
  std::array<int, kMaxRotorsPerUnit> s{};
  for (int j = 0; j < rotors; ++j) {
    const double x = v[static_cast<std::size_t>(j)];
    if (x != 1.0 && x != -1.0) n.fail(key + "[" + std::to_string(j) + "]", "+1 or -1");
    s[static_cast<std::size_t>(j)] = static_cast<int>(x);
  }
  return s;
}

Vec3 unit_vector(const YamlNode& n, const std::string& key) {
  const Vec3 v = n.vec3(key);
  if (v.norm() < 1e-9) n.fail(key, "a non-zero vector");
  return v.normalized();
}

PlatformGeometry parse_geometry(const YamlNode& v, const RotorModel& rotor, double tilt_rate) {
  const YamlNode g = v.child("geometry");
  const std::string type = g.one_of("type", {"radial", "explicit"});
  if (type == "radial") {
    RadialLayout L;
    L.arms = g.integer("arms", 1, kMaxTiltUnits);
    L.arm_length_m = g.positive("arm_length_m");
    L.first_arm_angle_rad = g.number("first_arm_angle_deg") * kDegToRad;
    L.rotors_per_unit = g.integer("rotors_per_unit", 1, kMaxRotorsPerUnit);
    L.spin = parse_spin(g, "spin", L.rotors_per_unit);
    L.alternate_spin = g.boolean_or("alternate_spin", false);
    L.tilt_locked = g.boolean("tilt_locked");
    if (L.tilt_locked || g.has("locked_angles_deg")) {
      const auto a = g.numbers("locked_angles_deg", static_cast<std::size_t>(L.arms),
                               -std::numeric_limits<double>::infinity());
      for (int i = 0; i < L.arms; ++i) L.locked_angle_rad[static_cast<std::size_t>(i)] = a[static_cast<std::size_t>(i)] * kDegToRad;
    }
    return radial_geometry(L, rotor, tilt_rate);
  }
  PlatformGeometry geo;
  geo.rotor = rotor;
  geo.tilt_rate_limit_rad_s = tilt_rate;
  const YamlNode units = g.child("units");
  const std::size_t n = units.size();
  if (n < 1 || n > static_cast<std::size_t>(kMaxTiltUnits))
    g.fail("units", "a list of 1 to " + std::to_string(kMaxTiltUnits) + " tilt units");
  geo.n_units = static_cast<int>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const YamlNode u = units.at(i);
    TiltUnit& t = geo.units[i];
    t.position_B_m = u.vec3("position_m");
    t.tilt_axis_B = unit_vector(u, "tilt_axis");
    t.thrust_dir0_B = unit_vector(u, "thrust_dir0");
    if (std::abs(t.tilt_axis_B.dot(t.thrust_dir0_B)) > 1e-6)
      u.fail("thrust_dir0", "a direction perpendicular to tilt_axis");
    t.rotors = u.integer("rotors", 1, kMaxRotorsPerUnit);
    t.spin = parse_spin(u, "spin", t.rotors);
    t.tilt_locked = u.boolean_or("tilt_locked", false);
    t.locked_angle_rad = u.number_or("locked_angle_deg", 0.0) * kDegToRad;
  }
  return geo;
}
}  // namespace

VehicleConfig parse_vehicle(const YamlNode& root) {
  const YamlNode v = root.child("vehicle");
  VehicleConfig c;
  c.body.mass_kg = v.positive("mass_kg");
  c.body.J_B_kg_m2 = v.mat3("inertia_kg_m2");
  c.body.gravity_m_s2 = v.positive("gravity_m_s2");
  const Mat3& J = c.body.J_B_kg_m2;
  if ((J - J.transpose()).norm() > 1e-12 * J.norm())
    v.fail("inertia_kg_m2", "a symmetric matrix");
  if (Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues().minCoeff() <= 0.0)
    v.fail("inertia_kg_m2", "a positive-definite matrix (all principal moments > 0)");

  const YamlNode r = v.child("rotor");
  RotorModel rotor;
  rotor.thrust_coeff_N_s2 = r.positive("thrust_coeff_N_s2");
  rotor.drag_coeff_Nm_s2 = r.non_negative("drag_coeff_Nm_s2");
  rotor.speed_min_rad_s = r.non_negative("speed_min_rad_s");
  rotor.speed_max_rad_s = r.positive("speed_max_rad_s");
  if (rotor.speed_min_rad_s > rotor.speed_max_rad_s)
    r.fail("speed_min_rad_s", "a value <= speed_max_rad_s (" + std::to_string(rotor.speed_max_rad_s) + ")");
  const double tilt_rate = v.positive("tilt_rate_limit_rad_s");

  c.geometry = parse_geometry(v, rotor, tilt_rate);
  try {
    Allocator check(c.geometry);
    (void)check;
  } catch (const std::invalid_argument&) {
    v.fail("geometry", "a geometry whose allocation matrix has rank 6 (it cannot produce every wrench)");
  }

  const YamlNode wl = v.child("wrench_limits");
  const auto f = wl.numbers("force_N", 3, 0.0);
  const auto t = wl.numbers("torque_Nm", 3, 0.0);
  c.limits.f_max_B_N = Vec3(f[0], f[1], f[2]);
  c.limits.tau_max_B_Nm = Vec3(t[0], t[1], t[2]);
  if (c.limits.f_max_B_N.z() <= c.body.mass_kg * c.body.gravity_m_s2)
    wl.fail("force_N[2]", "a vertical force limit above the vehicle's weight m·g = " +
                              std::to_string(c.body.mass_kg * c.body.gravity_m_s2) + " N");
  return c;
}

}  // namespace omav::config
