// The simulated plant's ground (sim_hal/plant/ground.hpp): resting, take-off, landing, and no
// change at all when the ground is disabled.
#include "sim_hal/plant/ground.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <tuple>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"
#include "sim_hal/plant/plant.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::sim {
namespace {

constexpr double kG = 9.81;
constexpr double kMass = 4.5;
constexpr double kDt = 1e-3;  // physics_rate_hz 1000

PlantParams params() {
  PlantParams p;
  p.body.mass_kg = kMass;
  p.body.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  p.body.gravity_m_s2 = kG;
  RotorModel r;
  r.thrust_coeff_N_s2 = 1e-5;
  r.drag_coeff_Nm_s2 = 1.6e-7;
  r.speed_max_rad_s = 1000.0;
  p.geometry = radial_geometry(RadialLayout{}, r, 3.0);
  p.physics_rate_hz = 1.0 / kDt;
  return p;
}

PlantParams ground_params(double z_m) {
  PlantParams p = params();
  p.ground.enabled = true;
  p.ground.z_m = z_m;
  return p;
}

// All rotors at the same speed, tilts at zero (thrust along +z_B): T = n k_f ω².
hal::ActuatorCommand equal_rotor_command(const PlatformGeometry& g, double w_rad_s) {
  hal::ActuatorCommand c;
  c.armed = true;
  c.n_units = g.n_units;
  c.n_rotors = g.n_rotors();
  for (int k = 0; k < g.n_rotors(); ++k) c.rotor_speed_rad_s[static_cast<std::size_t>(k)] = w_rad_s;
  return c;
}

// Rotor speed giving a total vertical thrust of `factor` × m g (equal speeds, zero tilt).
double speed_for_weight_factor(const PlantParams& p, double factor) {
  return std::sqrt(factor * kMass * kG / (p.geometry.n_rotors() * p.geometry.rotor.thrust_coeff_N_s2));
}

hal::ActuatorCommand allocated_command(const PlatformGeometry& g, const Wrench& w) {
  Allocator a(g);
  AllocationResult r;
  EXPECT_TRUE(a.allocate(w, Vec6::Zero(), r));
  hal::ActuatorCommand c;
  c.armed = true;
  c.n_units = g.n_units;
  c.n_rotors = g.n_rotors();
  c.tilt_rad = r.tilt_rad;
  c.rotor_speed_rad_s = r.rotor_speed_rad_s;
  return c;
}

bool same_bits(const RigidBodyState& a, const RigidBodyState& b) {
  const Vec13 pa = a.packed(), pb = b.packed();
  return std::memcmp(pa.data(), pb.data(), sizeof(double) * 13) == 0;
}

TEST(GroundStartState, IsAtRestWithTheCoMAtZmAndAYawOnlyAttitude) {
  GroundParams g;
  g.z_m = 0.12;
  g.start_x_m = 1.5;
  g.start_y_m = -2.0;
  g.start_yaw_rad = 0.7;
  const RigidBodyState s = ground_start_state(g);
  EXPECT_EQ(s.p_W_m, Vec3(1.5, -2.0, 0.12));
  EXPECT_EQ(s.v_B_m_s, Vec3::Zero());
  EXPECT_EQ(s.w_B_rad_s, Vec3::Zero());
  // The body x axis points at heading 0.7 rad in the level plane, z_B stays +z_W.
  EXPECT_NEAR(((s.q_WB * Vec3::UnitX()) - Vec3(std::cos(0.7), std::sin(0.7), 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(((s.q_WB * Vec3::UnitZ()) - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(s.q_WB.norm(), 1.0, 1e-15);
}

// (a) Disarmed on the ground, with the shipped disturbance set and gusts pushing sideways and
// twisting: 10 s without a bit of motion.
TEST(Ground, DisarmedVehicleRestsExactlyStillForTenSeconds) {
  PlantParams p = ground_params(0.12);
  p.ground.start_x_m = 1.5;
  p.ground.start_y_m = -2.0;
  p.ground.start_yaw_rad = 0.7;
  p.force_disturbance_W_N = Vec3(1.0, -0.5, -2.0);
  p.torque_disturbance_B_Nm = Vec3(0.0, 0.0, 0.5);
  p.gust.std_N = 0.5;  // |gust_z| would need ~90σ to lift 4.5 kg
  Plant plant(p);
  const RigidBodyState x0 = ground_start_state(p.ground);
  plant.reset_disarmed(x0);
  EXPECT_TRUE(plant.on_ground());
  EXPECT_EQ(plant.rotor_speed_rad_s()[0], 0.0);
  for (int k = 0; k < 10000; ++k) {
    plant.step();
    ASSERT_TRUE(same_bits(plant.state(), x0)) << "moved at step " << k;
    ASSERT_TRUE(plant.on_ground()) << k;
  }
  EXPECT_TRUE(plant.state().packed().allFinite());
  EXPECT_NEAR(plant.time_s(), 10.0, 1e-12);
}

// (a') Armed at hover speed on the ground (reset()), then a thrust below the weight: the first
// step's rotor speed is already below hover, so the vehicle never leaves z_m.
TEST(Ground, ThrustBelowWeightKeepsTheVehicleDown) {
  const PlantParams p = ground_params(0.0);
  Plant plant(p);
  const RigidBodyState x0 = ground_start_state(p.ground);
  plant.reset(x0);
  plant.set_command(equal_rotor_command(p.geometry, speed_for_weight_factor(p, 0.9)));
  for (int k = 0; k < 2000; ++k) {
    plant.step();
    ASSERT_TRUE(same_bits(plant.state(), x0)) << k;
    ASSERT_TRUE(plant.on_ground()) << k;
  }
  // 0.9 m g is reached (the lag has settled): still down.
  EXPECT_NEAR(plant.actuator_wrench_B().f_B_N.z(), 0.9 * kMass * kG, 1e-6);
}

// (b) From hover speed on the ground, a command for T = 1.2 m g (equal rotors, zero tilt):
// the rotor speeds follow the first-order lag ω_k = ω_c + (ω_h − ω_c)(1 − α)^k,
// α = 1 − e^(−dt/τ), held during step k, so the vehicle leaves in step 1 and its world vertical
// acceleration in step k is (n k_f ω_k² − m g)/m. RK4 integrates a constant acceleration
// exactly, so what remains is rounding: the velocity (< 1 m/s here) differs from the
// prediction by a few ulp (~1e-16 m/s), i.e. ~1e-13 m/s² after dividing by dt; the lag
// computed in closed form vs. step by step differs by ~k ulp of ω (relative 1e-14 → 1e-13
// m/s² in a). 1e-9 m/s² leaves four orders of margin and is still 1e-9 of the 2 m/s² signal.
TEST(Ground, ThrustAboveWeightLiftsOffWithNetForceOverMass) {
  const PlantParams p = ground_params(0.0);
  Plant plant(p);
  plant.reset(ground_start_state(p.ground));
  const double w_h = speed_for_weight_factor(p, 1.0), w_c = speed_for_weight_factor(p, 1.2);
  plant.set_command(equal_rotor_command(p.geometry, w_c));
  const double alpha = 1.0 - std::exp(-kDt / p.rotor_time_constant_s);
  const double n_kf = p.geometry.n_rotors() * p.geometry.rotor.thrust_coeff_N_s2;
  double v_prev = 0.0, z_expected = 0.0;
  for (int k = 1; k <= 300; ++k) {
    plant.step();
    const double w_k = w_c + (w_h - w_c) * std::pow(1.0 - alpha, k);
    const double a_expected = (n_kf * w_k * w_k - kMass * kG) / kMass;
    const double v_z = plant.state().v_W_m_s().z();
    ASSERT_FALSE(plant.on_ground()) << "step " << k;
    EXPECT_NEAR((v_z - v_prev) / kDt, a_expected, 1e-9) << "step " << k;
    z_expected += v_prev * kDt + 0.5 * a_expected * kDt * kDt;
    v_prev = v_z;
  }
  EXPECT_NEAR(plant.state().p_W_m.z(), z_expected, 1e-9);
  EXPECT_GT(plant.state().p_W_m.z(), 0.05);  // ≈ ½·0.2g·(0.3 s)² minus the lag's share
  EXPECT_NEAR(plant.state().p_W_m.head<2>().norm(), 0.0, 1e-9);
}

// F_z is the world vertical force: on a vehicle landed with a 0.3 rad roll, the thrust along
// z_B counts with cos 0.3 = 0.955; 1.02 m g of thrust (0.975 m g vertical) keeps it down,
// 1.10 m g (1.051 m g vertical) lifts it at (T cos 0.3 − m g)/m.
TEST(Ground, OnlyTheWorldVerticalThrustOfATiltedVehicleLiftsIt) {
  const PlantParams p = ground_params(0.0);
  RigidBodyState x0;
  x0.q_WB = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
  const double alpha = 1.0 - std::exp(-kDt / p.rotor_time_constant_s);
  const double n_kf = p.geometry.n_rotors() * p.geometry.rotor.thrust_coeff_N_s2;
  {
    Plant plant(p);
    plant.reset_disarmed(x0);
    plant.set_command(equal_rotor_command(p.geometry, speed_for_weight_factor(p, 1.02)));
    for (int k = 0; k < 1000; ++k) {
      plant.step();
      ASSERT_TRUE(same_bits(plant.state(), x0)) << "moved at step " << k;
    }
  }
  Plant plant(p);
  plant.reset_disarmed(x0);
  const double w_c = speed_for_weight_factor(p, 1.10);
  plant.set_command(equal_rotor_command(p.geometry, w_c));
  for (int k = 1; k <= 1000; ++k) {
    plant.step();
    const double w_k = w_c * (1.0 - std::pow(1.0 - alpha, k));
    const double T_z = n_kf * w_k * w_k * std::cos(0.3);
    if (T_z < kMass * kG * (1.0 - 1e-9)) {
      ASSERT_TRUE(same_bits(plant.state(), x0)) << "moved at step " << k;
    } else if (T_z > kMass * kG * (1.0 + 1e-9)) {
      ASSERT_FALSE(plant.on_ground()) << k;
      EXPECT_NEAR(plant.state().v_W_m_s().z() / kDt, (T_z - kMass * kG) / kMass, 1e-8);
      return;
    }
  }
  FAIL() << "never lifted off";
}

// The world force disturbance is part of F_z: an updraft of 0.2 m g lifts a vehicle whose
// 0.9 m g of thrust alone would not; a down-force of 0.2 m g holds one with 1.1 m g down.
TEST(Ground, TheWorldForceDisturbanceCountsInTheNetVerticalForce) {
  const double mg = kMass * kG;
  for (const auto& [thrust_factor, df_z, lifts] : {std::tuple<double, double, bool>{0.9, 0.2 * mg, true},
                                                  std::tuple<double, double, bool>{1.1, -0.2 * mg, false}}) {
    PlantParams p = ground_params(0.0);
    p.force_disturbance_W_N = Vec3(0.0, 0.0, df_z);
    Plant plant(p);
    const RigidBodyState x0 = ground_start_state(p.ground);
    plant.reset(x0);  // rotors at hover: thrust m g, then the lag towards the command
    plant.set_command(equal_rotor_command(p.geometry, speed_for_weight_factor(p, thrust_factor)));
    for (int k = 0; k < 500; ++k) plant.step();
    if (lifts) {
      // Net (0.9 + 0.2 − 1) m g after the lag: up ≈ ½ 0.1 g t², a few cm after 0.5 s.
      EXPECT_GT(plant.state().p_W_m.z(), 0.05) << thrust_factor;
      EXPECT_FALSE(plant.on_ground());
    } else {
      EXPECT_TRUE(same_bits(plant.state(), x0)) << thrust_factor;
      EXPECT_TRUE(plant.on_ground());
    }
  }
}

// (b') Rotors stopped (waiting for `arm`), then the allocation's command for 1.1 × the hover
// wrench: the rotors spin up as ω_i,k = ω_c,i (1 − (1 − α)^k); the vehicle stays exactly at z_m
// while the thrust T_k = k_f Σ ω_i,k² is below m g and lifts off in the first step with
// T_k > m g, accelerating at (T_k − m g)/m (tolerance as above, relative to T_k − m g ≈ 0.1 m/s²
// at most in that step).
TEST(Ground, SpinUpFromRestLiftsOffInTheStepWhereThrustExceedsWeight) {
  const PlantParams p = ground_params(0.3);
  Plant plant(p);
  const RigidBodyState x0 = ground_start_state(p.ground);
  plant.reset_disarmed(x0);
  Wrench w = hover_wrench(p.body, Quat::Identity());
  w.f_B_N *= 1.1;
  const hal::ActuatorCommand c = allocated_command(p.geometry, w);
  for (int i = 0; i < c.n_units; ++i) ASSERT_LT(std::abs(c.tilt_rad[static_cast<std::size_t>(i)]), 1e-9);
  plant.set_command(c);
  const double alpha = 1.0 - std::exp(-kDt / p.rotor_time_constant_s);
  auto thrust_at = [&](int k) {
    const double s = 1.0 - std::pow(1.0 - alpha, k);
    double T = 0.0;
    for (int r = 0; r < c.n_rotors; ++r) {
      const double wr = c.rotor_speed_rad_s[static_cast<std::size_t>(r)] * s;
      T += p.geometry.rotor.thrust_coeff_N_s2 * wr * wr;
    }
    return T;
  };
  const double mg = kMass * kG;
  int k_lift = 0;
  for (int k = 1; k <= 500 && k_lift == 0; ++k) {
    plant.step();
    const double T_k = thrust_at(k);
    if (T_k < mg * (1.0 - 1e-9)) {
      ASSERT_TRUE(same_bits(plant.state(), x0)) << "moved at step " << k << " with T < m g";
      ASSERT_TRUE(plant.on_ground()) << k;
    } else if (T_k > mg * (1.0 + 1e-9)) {
      k_lift = k;
      ASSERT_FALSE(plant.on_ground()) << k;
      // From rest: v_z = a dt after the first free step.
      EXPECT_NEAR(plant.state().v_W_m_s().z() / kDt, (T_k - mg) / kMass, 1e-8) << k;
      EXPECT_GT(plant.state().p_W_m.z(), p.ground.z_m);
    }
  }
  ASSERT_GT(k_lift, 1);
  // T_k > m g ⇔ (1 − (1 − α)^k)² > 1/1.1: the predicted liftoff step in closed form.
  const int k_pred = static_cast<int>(std::ceil(std::log(1.0 - std::sqrt(1.0 / 1.1)) / std::log(1.0 - alpha)));
  EXPECT_EQ(k_lift, k_pred);
  // The next step accelerates freely too: Δv_z/dt = (T_{k+1} − m g)/m.
  const double v_lift = plant.state().v_W_m_s().z();
  plant.step();
  EXPECT_FALSE(plant.on_ground());
  EXPECT_NEAR((plant.state().v_W_m_s().z() - v_lift) / kDt, (thrust_at(k_lift + 1) - mg) / kMass, 1e-8);
}

// (c) A drop from h = 0.5 m with the rotors stopped: free fall z = z0 − g t²/2 (RK4 exact),
// contact in the first step whose end reaches z_m, k_td = ceil(√(2h/g)/dt); then z = z_m,
// v = 0, w = 0 for good (no bounce), and no step ends below z_m.
TEST(Ground, DropFromHalfAMetreLandsAtTheFreeFallTimeWithoutBounce) {
  const double z_m = 0.12, h = 0.5;
  const PlantParams p = ground_params(z_m);
  Plant plant(p);
  RigidBodyState x0;
  x0.p_W_m = Vec3(0.3, -0.4, z_m + h);
  x0.q_WB = Quat(Eigen::AngleAxisd(0.1, Vec3(1.0, 2.0, 0.0).normalized()));  // tilted: kept
  plant.reset_disarmed(x0);
  EXPECT_FALSE(plant.on_ground());
  const int k_pred = static_cast<int>(std::ceil(std::sqrt(2.0 * h / kG) / kDt));
  int k_td = 0;
  RigidBodyState landed;
  for (int k = 1; k <= 3000; ++k) {
    const RigidBodyState before = plant.state();
    plant.step();
    const RigidBodyState& x = plant.state();
    ASSERT_GE(x.p_W_m.z(), z_m) << "below the ground at step " << k;
    if (k_td == 0 && plant.on_ground()) {
      k_td = k;
      landed = x;
      EXPECT_EQ(x.q_WB.coeffs(), before.q_WB.coeffs());  // attitude as it touched down
      EXPECT_NEAR(before.v_W_m_s().z(), -kG * (k - 1) * kDt, 1e-9);
    }
    if (k_td == 0) {
      const double t = k * kDt;
      EXPECT_NEAR(x.p_W_m.z(), z_m + h - 0.5 * kG * t * t, 1e-9) << k;
    } else {
      ASSERT_TRUE(plant.on_ground()) << "bounced at step " << k;
      ASSERT_TRUE(same_bits(x, landed)) << "moved after touchdown, step " << k;
    }
  }
  EXPECT_NEAR(k_td, k_pred, 1);
  EXPECT_NEAR((landed.p_W_m - Vec3(0.3, -0.4, z_m)).norm(), 0.0, 1e-12);  // straight down
  EXPECT_EQ(landed.p_W_m.z(), z_m);
  EXPECT_EQ(landed.v_B_m_s, Vec3::Zero());
  EXPECT_EQ(landed.w_B_rad_s, Vec3::Zero());
}

// (c') Touchdown with horizontal speed and body rate: inelastic, and resting after it zeroes
// the horizontal velocity and the body rate too.
TEST(Ground, TouchdownWhileMovingAndSpinningStopsEverything) {
  const double z_m = 0.0;
  const PlantParams p = ground_params(z_m);
  Plant plant(p);
  RigidBodyState x0;
  x0.p_W_m = Vec3(0.0, 0.0, 0.2);
  x0.v_B_m_s = Vec3(1.0, 0.5, -0.5);
  x0.w_B_rad_s = Vec3(0.0, 0.0, 0.8);
  plant.reset_disarmed(x0);
  int k_td = 0;
  for (int k = 1; k <= 1000; ++k) {
    plant.step();
    ASSERT_GE(plant.state().p_W_m.z(), z_m);
    if (plant.on_ground() && k_td == 0) k_td = k;
  }
  // z(t) = 0.2 − 0.5 t − g t²/2 = 0 ⇒ t = (−0.5 + √(0.25 + 2 g 0.2))/g.
  const double t_td = (-0.5 + std::sqrt(0.25 + 2.0 * kG * 0.2)) / kG;
  EXPECT_NEAR(k_td, std::ceil(t_td / kDt), 1);
  EXPECT_TRUE(plant.on_ground());
  EXPECT_EQ(plant.state().v_B_m_s, Vec3::Zero());
  EXPECT_EQ(plant.state().w_B_rad_s, Vec3::Zero());
  // It slid (frictionless in the air) ≈ |v_xy| t_td before touching, then stopped.
  EXPECT_NEAR(plant.state().p_W_m.head<2>().norm(), std::sqrt(1.25) * t_td, std::sqrt(1.25) * 2 * kDt);
}

// A touchdown while the net force already lifts (a landing flare too late): the step that
// would end below z_m ends on it with the downward velocity removed and the horizontal one
// kept; the next step accelerates up from v_z = 0 at (T − m g)/m.
TEST(Ground, TouchdownUnderUpwardNetForceStopsAtZmAndLiftsOffAgain) {
  const double z_m = 0.05;
  const PlantParams p = ground_params(z_m);
  Plant plant(p);
  RigidBodyState x0;
  x0.p_W_m = Vec3(0.0, 0.0, z_m + 0.001);
  x0.v_B_m_s = Vec3(0.4, 0.0, -2.0);  // reaches z_m within the first 1 ms step
  plant.reset(x0);                     // rotors at hover speed
  const double w_c = speed_for_weight_factor(p, 1.2);
  plant.set_command(equal_rotor_command(p.geometry, w_c));
  plant.step();
  ASSERT_TRUE(plant.on_ground());
  EXPECT_EQ(plant.state().p_W_m.z(), z_m);
  // Zero up to the rounding of the world → body → world round trip (ulp of |v| ≈ 2 m/s).
  EXPECT_NEAR(plant.state().v_W_m_s().z(), 0.0, 1e-15);
  EXPECT_NEAR(plant.state().v_W_m_s().x(), 0.4, 1e-12);  // frictionless: not resting
  const double alpha = 1.0 - std::exp(-kDt / p.rotor_time_constant_s);
  const double w_2 = w_c + (speed_for_weight_factor(p, 1.0) - w_c) * (1.0 - alpha) * (1.0 - alpha);
  const double n_kf = p.geometry.n_rotors() * p.geometry.rotor.thrust_coeff_N_s2;
  plant.step();
  EXPECT_FALSE(plant.on_ground());
  EXPECT_GT(plant.state().p_W_m.z(), z_m);
  EXPECT_NEAR(plant.state().v_W_m_s().z() / kDt, (n_kf * w_2 * w_2 - kMass * kG) / kMass, 1e-9);
}

// The contact function alone, for the branch the plant reaches only briefly: a step that ends
// below z_m while the net force already lifts (landing flare) keeps the horizontal world
// velocity and the rotation and removes only the downward velocity; body/world conversion
// checked with a tilted attitude.
TEST(GroundContact, LiftingContactRemovesOnlyTheDownwardWorldVelocity) {
  RigidBodyState before, after;
  before.p_W_m = Vec3(1.0, 2.0, 0.001);
  before.q_WB = Quat(Eigen::AngleAxisd(0.2, Vec3::UnitY()));
  after.p_W_m = Vec3(1.01, 2.02, -0.002);
  after.q_WB = Quat(Eigen::AngleAxisd(0.3, Vec3(1.0, 1.0, 0.0).normalized()));
  const Vec3 v_W(0.3, 0.2, -1.0);
  after.v_B_m_s = after.q_WB.conjugate() * v_W;
  after.w_B_rad_s = Vec3(0.1, -0.2, 0.3);
  RigidBodyState x = after;
  EXPECT_TRUE(apply_ground_contact(0.0, before, +5.0, x));
  EXPECT_EQ(x.p_W_m.z(), 0.0);
  EXPECT_EQ(x.p_W_m.head<2>(), after.p_W_m.head<2>());
  EXPECT_NEAR((x.v_W_m_s() - Vec3(0.3, 0.2, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(x.w_B_rad_s, after.w_B_rad_s);
  EXPECT_EQ(x.q_WB.coeffs(), after.q_WB.coeffs());

  // Moving up through z_m from below (e.g. placed below): nothing to remove but the depth.
  RigidBodyState up = after;
  up.v_B_m_s = after.q_WB.conjugate() * Vec3(0.0, 0.0, 0.4);
  EXPECT_TRUE(apply_ground_contact(0.0, before, +5.0, up));
  EXPECT_NEAR((up.v_W_m_s() - Vec3(0.0, 0.0, 0.4)).norm(), 0.0, 1e-15);

  // Resting (F_z ≤ 0, F_z = 0 included): held at the step's start pose on z_m, all still.
  for (double F_z : {-5.0, 0.0}) {
    RigidBodyState r = after;
    EXPECT_TRUE(apply_ground_contact(0.0, before, F_z, r));
    EXPECT_EQ(r.p_W_m, Vec3(1.0, 2.0, 0.0));
    EXPECT_EQ(r.q_WB.coeffs(), before.q_WB.coeffs());
    EXPECT_EQ(r.v_B_m_s, Vec3::Zero());
    EXPECT_EQ(r.w_B_rad_s, Vec3::Zero());
  }

  // Above z_m: free, untouched whatever the force.
  RigidBodyState f = after;
  f.p_W_m.z() = 1e-12;
  EXPECT_FALSE(apply_ground_contact(0.0, before, -5.0, f));
  EXPECT_TRUE(same_bits(f, [&] { RigidBodyState a = after; a.p_W_m.z() = 1e-12; return a; }()));
}

TEST(GroundContact, NetVerticalForceRotatesTheActuatorForceIntoTheWorld) {
  RigidBodyParams b;
  b.mass_kg = 2.0;
  b.gravity_m_s2 = 10.0;
  // 30 N along z_B with the body rolled 60°: 15 N up; plus a 3 N world disturbance; minus 20 N.
  const Quat q(Eigen::AngleAxisd(M_PI / 3.0, Vec3::UnitX()));
  EXPECT_NEAR(net_vertical_force_W_N(b, q, Vec3(0, 0, 30.0), Vec3(1.0, 0.0, 3.0)), 15.0 + 3.0 - 20.0, 1e-12);
}

// (d) Ground disabled: each step is exactly the free RK4 step of eq. (4)-(5) with the wrench
// and disturbance the plant reports (the code before the ground), over a figure-eight-like
// sequence of allocated commands with gusts; the ground's other parameters change nothing; and
// the vehicle falls through z_m.
TEST(Ground, DisabledGroundLeavesEveryStepBitIdentical) {
  PlantParams p = params();
  p.force_disturbance_W_N = Vec3(1.0, -0.5, -2.0);
  p.torque_disturbance_B_Nm = Vec3(0.0, 0.0, 0.5);
  p.gust.std_N = 0.5;
  p.mismatch.mass_scale = 1.05;
  PlantParams q = p;  // disabled, with a ground that would be above the vehicle
  q.ground.z_m = 5.0;
  q.ground.start_x_m = 3.0;
  ASSERT_FALSE(p.ground.enabled);
  Plant a(p), b(q);
  RigidBodyState x0;
  x0.p_W_m = Vec3(0.0, 0.0, 1.0);
  a.reset(x0);
  b.reset(x0);
  const double dt = 1.0 / p.physics_rate_hz;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * dt;
    if (k % 5 == 0) {  // a new command at 200 Hz: hover plus figure-eight-like wrench harmonics
      Wrench w = hover_wrench(p.body, Quat::Identity());
      w.f_B_N += Vec3(3.0 * std::sin(2 * M_PI * t / 10.0), 2.0 * std::sin(2 * M_PI * t / 5.0),
                      4.0 * std::sin(2 * M_PI * t / 3.0));
      w.tau_B_Nm = Vec3(0.2 * std::sin(2 * M_PI * t / 5.0), 0.2 * std::sin(2 * M_PI * t / 4.0),
                        0.1 * std::sin(2 * M_PI * t / 10.0));
      const hal::ActuatorCommand c = allocated_command(p.geometry, w);
      a.set_command(c);
      b.set_command(c);
    }
    const RigidBodyState before = a.state();
    a.step();
    b.step();
    const RigidBodyState x_free =
        rigid_body_rk4(a.true_body(), before, a.actuator_wrench_B(), a.disturbance(), dt);
    ASSERT_TRUE(same_bits(a.state(), x_free)) << "step " << k;
    ASSERT_TRUE(same_bits(a.state(), b.state())) << "step " << k;
    ASSERT_FALSE(a.on_ground());
    ASSERT_FALSE(b.on_ground());
  }
  // Without a ground, zero thrust falls through any z_m: exactly z0 − g t²/2.
  PlantParams f = params();
  f.ground.z_m = 0.0;
  Plant fall(f);
  RigidBodyState xf;
  xf.p_W_m = Vec3(0.0, 0.0, 0.5);
  fall.reset_disarmed(xf);
  for (int k = 0; k < 1000; ++k) fall.step();
  EXPECT_NEAR(fall.state().p_W_m.z(), 0.5 - 0.5 * kG, 1e-9);
  EXPECT_FALSE(fall.on_ground());
}

TEST(Ground, ContactStepsDoNotAllocate) {
  PlantParams p = ground_params(0.0);
  p.gust.std_N = 0.5;
  Plant plant(p);
  RigidBodyState x0;
  x0.p_W_m = Vec3(0.0, 0.0, 0.05);
  plant.reset_disarmed(x0);
  const hal::ActuatorCommand up = equal_rotor_command(p.geometry, speed_for_weight_factor(p, 1.3));
  test::HeapGuard guard;
  for (int k = 0; k < 300; ++k) plant.step();  // drop, touchdown, rest
  plant.set_command(up);
  for (int k = 0; k < 300; ++k) plant.step();  // lift-off
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_FALSE(plant.on_ground());
}

}  // namespace
}  // namespace omav::sim
