#include "sim_hal/plant/plant.hpp"

#include <gtest/gtest.h>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::sim {
namespace {

PlantParams params() {
  PlantParams p;
  p.body.mass_kg = 4.5;
  p.body.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  RotorModel r;
  r.thrust_coeff_N_s2 = 1e-5;
  r.drag_coeff_Nm_s2 = 1.6e-7;
  r.speed_max_rad_s = 1000.0;
  p.geometry = radial_geometry(RadialLayout{}, r, 3.0);
  return p;
}

hal::ActuatorCommand command_for(const PlatformGeometry& g, const Wrench& w) {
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

TEST(Plant, HoverCommandHoldsTheVehicleStill) {
  const PlantParams p = params();
  Plant plant(p);
  plant.set_command(command_for(p.geometry, hover_wrench(p.body, Quat::Identity())));
  for (int k = 0; k < 2000; ++k) plant.step();
  EXPECT_LT(plant.state().p_W_m.norm(), 1e-9);
  EXPECT_NEAR(plant.time_s(), 2.0, 1e-12);
}

TEST(Plant, ConstantWorldForceAcceleratesAtForceOverMass) {
  PlantParams p = params();
  p.force_disturbance_W_N = Vec3(0.9, 0.0, 0.0);
  Plant plant(p);
  plant.set_command(command_for(p.geometry, hover_wrench(p.body, Quat::Identity())));
  for (int k = 0; k < 1000; ++k) plant.step();
  // x = ½ (F/m) t² after 1 s.
  EXPECT_NEAR(plant.state().p_W_m.x(), 0.5 * 0.9 / 4.5, 1e-9);
}

TEST(Plant, TiltDisturbanceHasTheHandDerivedValueAtSixtyDegreesOfPitchAndUpsideDown) {
  PlantParams p = params();
  p.force_disturbance_W_N = Vec3(1.0, 0.0, 0.0);
  p.torque_disturbance_B_Nm = Vec3(0.0, 0.0, 0.5);
  p.tilt.force_B_N = Vec3(0.0, 0.0, -3.0);
  p.tilt.torque_B_Nm = Vec3(0.0, 0.2, 0.0);
  Plant plant(p);
  RigidBodyState x;
  // Level: no tilt term, only the constant ones.
  plant.reset(x);
  EXPECT_NEAR((plant.disturbance().df_W_N - Vec3(1.0, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((plant.disturbance().dtau_B_Nm - Vec3(0.0, 0.0, 0.5)).norm(), 0.0, 1e-15);
  // 60° of pitch: cos γ = ½, Δf_B = ½ (0, 0, −3) = (0, 0, −1.5); R_y(60°) maps body z to
  // (sin 60°, 0, cos 60°) in the world: Δf_W = −1.5 (0.8660, 0, 0.5) = (−1.2990, 0, −0.75).
  x.q_WB = Quat(Eigen::AngleAxisd(M_PI / 3.0, Vec3::UnitY()));
  plant.reset(x);
  const Disturbance d = plant.disturbance();
  EXPECT_NEAR(d.df_W_N.x(), 1.0 - 1.5 * std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(d.df_W_N.y(), 0.0, 1e-12);
  EXPECT_NEAR(d.df_W_N.z(), -0.75, 1e-12);
  EXPECT_NEAR((d.dtau_B_Nm - Vec3(0.0, 0.1, 0.5)).norm(), 0.0, 1e-12);
  // Upside down (180° of roll): cos γ = −1, twice the 90° values; body z is world −z, so the
  // body force (0, 0, −6) is +6 N up in the world.
  x.q_WB = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX()));
  plant.reset(x);
  EXPECT_NEAR((plant.disturbance().df_W_N - Vec3(1.0, 0.0, 6.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((plant.disturbance().dtau_B_Nm - Vec3(0.0, 0.4, 0.5)).norm(), 0.0, 1e-12);
}

TEST(Plant, ForceStepActsFromItsTimeOn) {
  PlantParams p = params();
  p.step.time_s = 0.5;
  p.step.force_W_N = Vec3(0.0, 4.5, 0.0);
  Plant plant(p);
  plant.set_command(command_for(p.geometry, hover_wrench(p.body, Quat::Identity())));
  for (int k = 0; k < 499; ++k) plant.step();
  EXPECT_EQ(plant.disturbance().df_W_N.norm(), 0.0);
  EXPECT_NEAR(plant.state().p_W_m.y(), 0.0, 1e-12);
  for (int k = 0; k < 1001; ++k) plant.step();
  // From t = 0.5 s on: y = ½ (F/m) (t − 0.5)² = ½ · 1 m/s² · 1 s² after 1.5 s (the step acts
  // on the RK4 step that starts at 0.5 s: exact for a constant force).
  EXPECT_NEAR(plant.disturbance().df_W_N.y(), 4.5, 1e-15);
  EXPECT_NEAR(plant.state().p_W_m.y(), 0.5, 1e-9);
}

TEST(Plant, MassMismatchMakesTheModelHoverWrenchSink) {
  PlantParams p = params();
  p.mismatch.mass_scale = 1.05;
  Plant plant(p);
  plant.set_command(command_for(p.geometry, hover_wrench(p.body, Quat::Identity())));
  for (int k = 0; k < 1000; ++k) plant.step();
  // The rotors start at the true hover speed and lag (τ = 20 ms) to the model's, so the
  // deficit a = −g·0.05/1.05 builds up as 1 − e^(−t/τ) (linearised in the small speed change):
  // z(t) = a [t²/2 − τ t + τ² (1 − e^(−t/τ))]. The lag is updated before each 1 ms step, so
  // the held thrust leads the continuous lag by half a step: τ_eff = τ − dt/2. What remains
  // (≈5e-5 m) is the ω² nonlinearity of the thrust.
  const double a = -9.81 * 0.05 / 1.05, tau = 0.02 - 0.0005, t = 1.0;
  EXPECT_NEAR(plant.state().p_W_m.z(), a * (t * t / 2 - tau * t + tau * tau * (1 - std::exp(-t / tau))), 1e-4);
}

TEST(Plant, RotorSpeedFollowsAFirstOrderLag) {
  PlantParams p = params();
  Plant plant(p);
  hal::ActuatorCommand c = command_for(p.geometry, hover_wrench(p.body, Quat::Identity()));
  const double w0 = c.rotor_speed_rad_s[0];
  for (int k = 0; k < 12; ++k) c.rotor_speed_rad_s[static_cast<std::size_t>(k)] = w0 + 100.0;
  plant.set_command(c);
  for (int k = 0; k < 20; ++k) plant.step();  // one time constant (20 ms)
  EXPECT_NEAR(plant.rotor_speed_rad_s()[0] - w0, 100.0 * (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(Plant, TiltServoIsRateLimited) {
  PlantParams p = params();
  Plant plant(p);
  hal::ActuatorCommand c = command_for(p.geometry, hover_wrench(p.body, Quat::Identity()));
  c.tilt_rad[0] = 1.0;  // a 1 rad step
  plant.set_command(c);
  for (int k = 0; k < 100; ++k) plant.step();  // 0.1 s at 3 rad/s → 0.3 rad
  EXPECT_NEAR(plant.tilt_rad()[0], 0.3, 1e-9);
  EXPECT_NEAR(plant.tilt_rate_rad_s()[0], 3.0, 1e-9);
}

TEST(Plant, DisarmedSpinsDownAndNanCommandsAreIgnored) {
  PlantParams p = params();
  Plant plant(p);
  hal::ActuatorCommand c = command_for(p.geometry, hover_wrench(p.body, Quat::Identity()));
  c.tilt_rad[2] = NAN;
  c.rotor_speed_rad_s[3] = NAN;
  plant.set_command(c);
  for (int k = 0; k < 10; ++k) plant.step();
  EXPECT_TRUE(std::isfinite(plant.tilt_rad()[2]));
  EXPECT_TRUE(plant.state().p_W_m.allFinite());
  c.armed = false;
  plant.set_command(c);
  for (int k = 0; k < 200; ++k) plant.step();
  EXPECT_LT(plant.rotor_speed_rad_s()[0], 1.0);
}

TEST(Plant, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  PlantParams p = params();
  p.noise.position_m = 0.002;
  Plant a(p), b(p);
  double ss = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const auto ma = a.measure(), mb = b.measure();
    EXPECT_EQ(ma.x.p_W_m, mb.x.p_W_m);
    ss += ma.x.p_W_m.squaredNorm();
  }
  // E|e|² = 3σ²; with 12000 samples the estimate of σ is within a few percent.
  EXPECT_NEAR(std::sqrt(ss / (3.0 * n)), 0.002, 0.0001);
}

TEST(Plant, CentreOfMassOffsetCreatesATorque) {
  PlantParams p = params();
  p.mismatch.com_offset_B_m = Vec3(0.01, 0.0, 0.0);
  Plant plant(p);
  plant.set_command(command_for(p.geometry, hover_wrench(p.body, Quat::Identity())));
  plant.step();
  // Thrust m g along z applied 1 cm behind the true CoM: τ_y = +0.01 · m g ... r × F with
  // r = −offset: (−0.01, 0, 0) × (0, 0, F) = (0, 0.01 F, 0).
  EXPECT_NEAR(plant.actuator_wrench_B().tau_B_Nm.y(), 0.01 * 4.5 * 9.81, 1e-3);
}

TEST(Plant, StepAndMeasureDoNotAllocate) {
  PlantParams p = params();
  p.noise.position_m = 0.002;
  p.gust.std_N = 0.5;
  Plant plant(p);
  test::HeapGuard guard;
  for (int k = 0; k < 100; ++k) {
    plant.step();
    (void)plant.measure();
  }
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace omav::sim
