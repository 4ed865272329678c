#include "app/config/vehicle_config.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"

namespace omav::config {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Plausibility ranges (docs/config.md): wide enough for any multirotor OMAV that flies, from a
// 0.1 kg micro platform to a 100 kg heavy lifter; narrow enough that a unit slip (g typed as
// kg, rpm as rad/s, mm as m) or a lost exponent digit fails at start-up.
struct Range {
  double lo, hi;
  const char* unit;
  const char* why;
};
// Micro tilt-rotor frames start near 0.1 kg; 100 kg is beyond the largest multirotor lifters.
constexpr Range kMass{0.1, 100.0, "kg", "a flying OMAV's mass"};
// Each principal moment is ~ m r^2 with m in [0.1, 100] kg and r in [0.01, 1] m.
constexpr Range kInertia{1e-5, 100.0, "kg m^2", "each principal moment: m r^2 for m in [0.1, 100] kg, r in [0.01, 1] m"};
// Earth's surface: 9.780 (equator) to 9.832 m/s^2 (poles), -0.003 m/s^2 per km of altitude.
constexpr Range kGravity{9.75, 9.85, "m/s^2", "Earth's surface gravity"};
// Rotor group from the CoM: a 2-inch-propeller micro frame (~3 cm) to a heavy lifter (3 m).
constexpr Range kArm{0.03, 3.0, "m", "rotor distance from the CoM"};
// k_f = C_T rho D^4 / (4 pi^2), C_T 0.05..0.2, rho 0.9..1.3 kg/m^3, D 0.05..1.2 m.
constexpr Range kThrustCoeff{5e-9, 2e-2, "N s^2", "C_T rho D^4/(4 pi^2) for 0.05..1.2 m propellers"};
// k_m / k_f = (C_Q / C_T) D with C_Q / C_T <= 0.15 and D <= 1.2 m; 0: drag torque neglected.
constexpr double kMaxDragToThrust_m = 0.2;
// Blade tip speed w D/2 stays subsonic (< ~250 m/s): 10000 rad/s is a 5 cm propeller's limit;
// 50 rad/s (480 rpm) lifts nothing.
constexpr Range kSpeedMax{50.0, 10000.0, "rad/s", "a subsonic propeller tip"};
// Tilt servos slew 60 deg in 0.03..1 s (1..35 rad/s); 0.1 leaves room for geared drives.
constexpr Range kTiltRate{0.1, 50.0, "rad/s", "a tilt servo's slew rate"};

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

double plausible(const YamlNode& n, const std::string& key, double v, const Range& r) {
  if (!(v >= r.lo && v <= r.hi))
    n.fail(key, "a number in [" + num(r.lo) + ", " + num(r.hi) + "] " + r.unit + " (" + r.why + "), got " + num(v));
  return v;
}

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
    L.arm_length_m = plausible(g, "arm_length_m", g.positive("arm_length_m"), kArm);
    L.first_arm_angle_rad = g.in_range("first_arm_angle_deg", -360.0, 360.0) * kDegToRad;
    L.rotors_per_unit = g.integer("rotors_per_unit", 1, kMaxRotorsPerUnit);
    L.spin = parse_spin(g, "spin", L.rotors_per_unit);
    L.alternate_spin = g.boolean_or("alternate_spin", false);
    L.tilt_locked = g.boolean("tilt_locked");
    if (L.tilt_locked || g.has("locked_angles_deg")) {
      const auto a = g.numbers("locked_angles_deg", static_cast<std::size_t>(L.arms), -180.0);
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i] > 180.0) g.fail("locked_angles_deg[" + std::to_string(i) + "]", "a number in [-180, 180] deg");
        L.locked_angle_rad[i] = a[i] * kDegToRad;
      }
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
    if (!(t.position_B_m.norm() <= kArm.hi))
      u.fail("position_m", "a position within " + num(kArm.hi) + " m of the CoM (" + kArm.why + "), got " +
                               num(t.position_B_m.norm()) + " m");
    t.tilt_axis_B = unit_vector(u, "tilt_axis");
    t.thrust_dir0_B = unit_vector(u, "thrust_dir0");
    if (std::abs(t.tilt_axis_B.dot(t.thrust_dir0_B)) > 1e-6)
      u.fail("thrust_dir0", "a direction perpendicular to tilt_axis");
    t.rotors = u.integer("rotors", 1, kMaxRotorsPerUnit);
    t.spin = parse_spin(u, "spin", t.rotors);
    t.tilt_locked = u.boolean_or("tilt_locked", false);
    t.locked_angle_rad = (u.has("locked_angle_deg") ? u.in_range("locked_angle_deg", -180.0, 180.0) : 0.0) * kDegToRad;
  }
  return geo;
}
}  // namespace

VehicleConfig parse_vehicle(const YamlNode& root) {
  const YamlNode v = root.child("vehicle");
  VehicleConfig c;
  c.body.mass_kg = plausible(v, "mass_kg", v.positive("mass_kg"), kMass);
  c.body.J_B_kg_m2 = v.mat3("inertia_kg_m2");
  c.body.gravity_m_s2 = plausible(v, "gravity_m_s2", v.positive("gravity_m_s2"), kGravity);
  const Mat3& J = c.body.J_B_kg_m2;
  if ((J - J.transpose()).norm() > 1e-12 * J.norm())
    v.fail("inertia_kg_m2", "a symmetric matrix");
  const Vec3 moments = Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues();  // ascending
  if (moments.minCoeff() <= 0.0)
    v.fail("inertia_kg_m2", "a positive-definite matrix (all principal moments > 0)");
  for (int k = 0; k < 3; ++k)
    plausible(v, "inertia_kg_m2", moments(k), kInertia);
  // Any rigid body: J_3 = ∫(x²+y²) dm <= ∫(y²+z²) dm + ∫(x²+z²) dm = J_1 + J_2.
  if (moments(2) > (moments(0) + moments(1)) * (1.0 + 1e-9))
    v.fail("inertia_kg_m2", "principal moments of a rigid body (largest <= sum of the other two), got " +
                                num(moments(0)) + ", " + num(moments(1)) + ", " + num(moments(2)));

  const YamlNode r = v.child("rotor");
  RotorModel rotor;
  rotor.thrust_coeff_N_s2 = plausible(r, "thrust_coeff_N_s2", r.positive("thrust_coeff_N_s2"), kThrustCoeff);
  rotor.drag_coeff_Nm_s2 = r.non_negative("drag_coeff_Nm_s2");
  if (rotor.drag_coeff_Nm_s2 > kMaxDragToThrust_m * rotor.thrust_coeff_N_s2)
    r.fail("drag_coeff_Nm_s2", "a number in [0, " + num(kMaxDragToThrust_m * rotor.thrust_coeff_N_s2) +
                                   "] N m s^2 (k_m/k_f = (C_Q/C_T) D <= " + num(kMaxDragToThrust_m) +
                                   " m), got " + num(rotor.drag_coeff_Nm_s2));
  rotor.speed_min_rad_s = r.non_negative("speed_min_rad_s");
  rotor.speed_max_rad_s = plausible(r, "speed_max_rad_s", r.positive("speed_max_rad_s"), kSpeedMax);
  if (rotor.speed_min_rad_s > rotor.speed_max_rad_s)
    r.fail("speed_min_rad_s", "a value <= speed_max_rad_s (" + std::to_string(rotor.speed_max_rad_s) + ")");
  const double tilt_rate = plausible(v, "tilt_rate_limit_rad_s", v.positive("tilt_rate_limit_rad_s"), kTiltRate);

  c.geometry = parse_geometry(v, rotor, tilt_rate);
  try {
    Allocator check(c.geometry);
    (void)check;
  } catch (const std::invalid_argument&) {
    v.fail("geometry", "a geometry whose allocation matrix has rank 6 (it cannot produce every wrench)");
  }

  if (v.has("allocation")) {
    const YamlNode a = v.child("allocation");
    const std::string method = a.one_of("method", {"pseudo_inverse", "min_power"});
    if (method == "min_power") {
      c.allocation.method = AllocationMethod::kMinPower;
      if (a.has("min_power")) {
        const YamlNode mp = a.child("min_power");
        MinPowerParams& p = c.allocation.min_power;
        if (mp.has("newton_iterations")) p.newton_iterations = mp.integer("newton_iterations", 1, 50);
        if (mp.has("smoothing_N")) p.smoothing_N = mp.in_range("smoothing_N", 1e-6, 10.0);
        if (mp.has("thrust_cap_fraction")) p.thrust_cap_fraction = mp.in_range("thrust_cap_fraction", 0.5, 1.0);
        if (mp.has("cap_penalty_1_N")) p.cap_penalty_1_N = mp.in_range("cap_penalty_1_N", 1e-3, 1e6);
        if (mp.has("thrust_floor_fraction"))
          p.thrust_floor_fraction = mp.in_range("thrust_floor_fraction", 0.0, 0.45);
        if (mp.has("null_tilt_rate_fraction"))
          p.null_tilt_rate_fraction = mp.in_range("null_tilt_rate_fraction", 0.01, 1.0);
      }
      try {
        Allocator check(c.geometry, c.allocation);
        (void)check;
      } catch (const std::invalid_argument& e) {
        a.fail("method", std::string("pseudo_inverse for this geometry (") + e.what() + ")");
      }
    } else if (a.has("min_power")) {
      a.fail("min_power", "no min_power block with method pseudo_inverse (it would be ignored)");
    }
  }

  const YamlNode wl = v.child("wrench_limits");
  const auto f = wl.numbers("force_N", 3, 0.0);
  const auto t = wl.numbers("torque_Nm", 3, 0.0);
  c.limits.f_max_B_N = Vec3(f[0], f[1], f[2]);
  c.limits.tau_max_B_Nm = Vec3(t[0], t[1], t[2]);
  // No body wrench beyond what every rotor at full speed gives together: sum of thrusts, and
  // sum of thrust x lever arm plus drag torques.
  const double w2 = rotor.speed_max_rad_s * rotor.speed_max_rad_s;
  double thrust_N = 0.0, torque_Nm = 0.0;
  for (int u = 0; u < c.geometry.n_units; ++u) {
    const TiltUnit& tu = c.geometry.units[static_cast<std::size_t>(u)];
    thrust_N += static_cast<double>(tu.rotors) * rotor.thrust_coeff_N_s2 * w2;
    torque_Nm += static_cast<double>(tu.rotors) * (rotor.thrust_coeff_N_s2 * tu.position_B_m.norm() + rotor.drag_coeff_Nm_s2) * w2;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (f[k] > thrust_N * (1.0 + 1e-12))
      wl.fail("force_N[" + std::to_string(k) + "]", "at most the rotors' total thrust n k_f w_max^2 = " +
                                                      num(thrust_N) + " N, got " + num(f[k]));
    if (t[k] > torque_Nm * (1.0 + 1e-12))
      wl.fail("torque_Nm[" + std::to_string(k) + "]",
              "at most the rotors' total torque sum (k_f |r| + k_m) w_max^2 = " + num(torque_Nm) + " N m, got " +
                  num(t[k]));
  }
  if (c.limits.f_max_B_N.z() <= c.body.mass_kg * c.body.gravity_m_s2)
    wl.fail("force_N[2]", "a vertical force limit above the vehicle's weight m·g = " +
                              std::to_string(c.body.mass_kg * c.body.gravity_m_s2) + " N");
  return c;
}

KeyField vehicle_keys() {
  using namespace keys;
  const KeySchema unit = mapping({value("position_m"), value("tilt_axis"), value("thrust_dir0"), value("rotors"),
                                  value("spin"), value("tilt_locked"), value("locked_angle_deg")});
  return key("vehicle",
             mapping({value("mass_kg"), value("inertia_kg_m2"), value("gravity_m_s2"),
                      key("geometry", selected_by("type", {value("type")},
                                                  {{"radial", {value("arms"), value("arm_length_m"),
                                                               value("first_arm_angle_deg"), value("rotors_per_unit"),
                                                               value("spin"), value("alternate_spin"),
                                                               value("tilt_locked"), value("locked_angles_deg")}},
                                                   {"explicit", {key("units", list_of(unit))}}})),
                      key("rotor", mapping({value("thrust_coeff_N_s2"), value("drag_coeff_Nm_s2"),
                                            value("speed_min_rad_s"), value("speed_max_rad_s")})),
                      value("tilt_rate_limit_rad_s"),
                      key("allocation", mapping({value("method"),
                                                 key("min_power", mapping({value("newton_iterations"),
                                                                           value("smoothing_N"),
                                                                           value("thrust_cap_fraction"),
                                                                           value("cap_penalty_1_N"),
                                                                           value("thrust_floor_fraction"),
                                                                           value("null_tilt_rate_fraction")}))})),
                      key("wrench_limits", mapping({value("force_N"), value("torque_Nm")}))}));
}

}  // namespace omav::config
