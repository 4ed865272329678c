#include "core/allocation/allocator.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/allocation/radial_geometry.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

// The paper's vehicle: hexagonal dodecacopter, coaxial pairs tilting about 0.3 m arms.
RotorModel rotor() {
  RotorModel r;
  r.thrust_coeff_N_s2 = 1.0e-5;     // 10 N at 1000 rad/s
  r.drag_coeff_Nm_s2 = 1.6e-7;
  r.speed_min_rad_s = 0.0;
  r.speed_max_rad_s = 1000.0;
  return r;
}
PlatformGeometry dodecacopter() { return radial_geometry(RadialLayout{}, rotor(), 3.0); }

TEST(Allocator, ReproducesRandomFeasibleWrenchesTo1e9) {
  Allocator alloc(dodecacopter());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> f(-15.0, 15.0), t(-2.0, 2.0);
  for (int k = 0; k < 500; ++k) {
    Wrench w{Vec3(f(rng), f(rng), 44.0 + f(rng)), Vec3(t(rng), t(rng), t(rng))};
    AllocationResult r;
    ASSERT_TRUE(alloc.allocate(w, Vec6::Zero(), r));
    ASSERT_FALSE(r.saturated);
    // A X = w, X rebuilt from the outputs: f_l = T sin α, f_v = T cos α.
    AllocVector X(allocation_columns(alloc.geometry()));
    for (int i = 0; i < 6; ++i) {
      const auto u = static_cast<std::size_t>(i);
      X(2 * i) = r.unit_thrust_N[u] * std::sin(r.tilt_rad[u]);
      X(2 * i + 1) = r.unit_thrust_N[u] * std::cos(r.tilt_rad[u]);
    }
    const Vec6 w_rebuilt = alloc.A() * X;
    EXPECT_LE((w_rebuilt - w.stacked()).norm(), 1e-9 * w.stacked().norm());
    // And the independent forward model from rotor speeds agrees.
    EXPECT_LE((r.wrench_achieved.stacked() - w.stacked()).norm(), 1e-9 * w.stacked().norm());
  }
}

TEST(Allocator, PseudoInverseIsMinimumNormRightInverse) {
  Allocator alloc(dodecacopter());
  const auto& A = alloc.A();
  const auto& P = alloc.A_pinv();
  EXPECT_LE((A * P - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
  // Moore-Penrose: P = Aᵀ (A Aᵀ)⁻¹ for full row rank.
  const AllocPinv P_ref = A.transpose() * (A * A.transpose()).inverse();
  EXPECT_LE((P - P_ref).norm(), 1e-10 * P_ref.norm());
}

TEST(Allocator, HoverGivesEqualRotorSpeedsAndVerticalTilts) {
  Allocator alloc(dodecacopter());
  const double m = 4.5, g = 9.81;
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate({Vec3(0, 0, m * g), Vec3::Zero()}, Vec6::Zero(), r));
  // 12 rotors share m g: ω = √(m g / (12 k_f)).
  const double omega = std::sqrt(m * g / (12.0 * 1.0e-5));
  for (std::size_t k = 0; k < 12; ++k) EXPECT_NEAR(r.rotor_speed_rad_s[k], omega, 1e-9);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(r.tilt_rad[i], 0.0, 1e-12);
}

TEST(Allocator, PureYawTorqueTiltsAllArmsTheSameWay) {
  // Yaw torque from tangential thrust: r × l = −L z, so every arm tilts by the same angle.
  Allocator alloc(dodecacopter());
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate({Vec3(0, 0, 44.0), Vec3(0, 0, 1.0)}, Vec6::Zero(), r));
  for (std::size_t i = 1; i < 6; ++i) EXPECT_NEAR(r.tilt_rad[i], r.tilt_rad[0], 1e-12);
  // Tangential force per arm: τ_z / (6 L), vertical 44/6: α = atan2(−τ/(6L), 44/6).
  EXPECT_NEAR(r.tilt_rad[0], std::atan2(-1.0 / (6 * 0.3), 44.0 / 6.0), 1e-12);
}

TEST(Allocator, TiltCommandsStayContinuousThroughPi) {
  // Rotate the commanded force around the body x axis through a full turn and beyond:
  // the tilt commands must never jump by more than the step's own change.
  Allocator alloc(dodecacopter());
  AllocationResult r;
  std::array<double, kMaxTiltUnits> prev{};
  bool first = true;
  for (int k = 0; k <= 1000; ++k) {
    const double phi = 4.0 * M_PI * k / 1000.0;  // two full turns
    const Vec3 f(0.0, -30.0 * std::sin(phi), 30.0 * std::cos(phi));
    ASSERT_TRUE(alloc.allocate({f, Vec3::Zero()}, Vec6::Zero(), r));
    if (!first) {
      for (std::size_t i = 0; i < 6; ++i) EXPECT_LT(std::abs(r.tilt_rad[i] - prev[i]), 0.1) << k << " " << i;
    }
    prev = r.tilt_rad;
    first = false;
  }
  // After two turns of the force the arms whose lateral axis is along y have turned ≈ 4π.
  double max_abs = 0.0;
  for (std::size_t i = 0; i < 6; ++i) max_abs = std::max(max_abs, std::abs(prev[i]));
  EXPECT_GT(max_abs, 3.0 * M_PI);
}

TEST(Allocator, SaturationScalesWrenchAndKeepsDirection) {
  Allocator alloc(dodecacopter());
  const Wrench w{Vec3(40.0, -20.0, 150.0), Vec3(1.0, -3.0, 2.0)};  // beyond 12 × 10 N
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate(w, Vec6::Zero(), r));
  EXPECT_TRUE(r.saturated);
  EXPECT_LT(r.scale, 1.0);
  const Vec6 a = r.wrench_achieved.stacked();
  EXPECT_NEAR(a.normalized().dot(w.stacked().normalized()), 1.0, 1e-12);
  EXPECT_NEAR(a.norm(), r.scale * w.stacked().norm(), 1e-9);
  double max_speed = 0.0;
  for (std::size_t k = 0; k < 12; ++k) max_speed = std::max(max_speed, r.rotor_speed_rad_s[k]);
  EXPECT_NEAR(max_speed, 1000.0, 1e-6);  // the binding rotor sits exactly at its limit
}

TEST(Allocator, ZeroThrustHoldsTiltAndIsFinite) {
  Allocator alloc(dodecacopter());
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate({Vec3(5.0, 3.0, 30.0), Vec3(0.2, 0, 0)}, Vec6::Zero(), r));
  const auto held = r.tilt_rad;
  ASSERT_TRUE(alloc.allocate({Vec3::Zero(), Vec3::Zero()}, Vec6::Ones(), r));
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isfinite(r.tilt_rad[i]));
    EXPECT_EQ(r.tilt_rad[i], held[i]);
    EXPECT_TRUE(std::isfinite(r.tilt_rate_rad_s[i]));
  }
  for (std::size_t k = 0; k < 12; ++k) EXPECT_EQ(r.rotor_speed_rad_s[k], 0.0);
}

TEST(Allocator, NanWrenchIsRejectedAndOutputUntouched) {
  Allocator alloc(dodecacopter());
  AllocationResult r;
  ASSERT_TRUE(alloc.allocate({Vec3(0, 0, 44.0), Vec3::Zero()}, Vec6::Zero(), r));
  const AllocationResult before = r;
  EXPECT_FALSE(alloc.allocate({Vec3(NAN, 0, 44.0), Vec3::Zero()}, Vec6::Zero(), r));
  for (std::size_t k = 0; k < 12; ++k) EXPECT_EQ(r.rotor_speed_rad_s[k], before.rotor_speed_rad_s[k]);
}

TEST(Allocator, TiltRateOfEq8MatchesFiniteDifference) {
  Allocator a1(dodecacopter()), a2(dodecacopter());
  const Vec6 w0 = (Vec6() << 3.0, -2.0, 45.0, 0.3, -0.2, 0.1).finished();
  const Vec6 wdot = (Vec6() << 20.0, 10.0, -5.0, 1.0, 2.0, -1.5).finished();
  const double h = 1e-6;
  AllocationResult r0, r1;
  ASSERT_TRUE(a1.allocate(Wrench::from_stacked(w0), wdot, r0));
  ASSERT_TRUE(a2.allocate(Wrench::from_stacked(w0 + h * wdot), wdot, r1));
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(r0.tilt_rate_rad_s[i], (r1.tilt_rad[i] - r0.tilt_rad[i]) / h, 1e-4);
}

TEST(Allocator, RankDeficientGeometryIsRefused) {
  // Tilts locked vertical: a flat hexacopter cannot produce lateral force.
  RadialLayout L;
  L.tilt_locked = true;
  EXPECT_THROW(Allocator(radial_geometry(L, rotor(), 3.0)), std::invalid_argument);
}

TEST(Allocator, FixedRotorHexacopterWithCantedRotorsIsExpressible) {
  // Fixed-rotor OMAV: single rotors, tilts locked at alternating ±30° about the arms.
  RadialLayout L;
  L.rotors_per_unit = 1;
  L.spin = {1, 0};
  L.alternate_spin = true;
  L.tilt_locked = true;
  for (std::size_t i = 0; i < 6; ++i) L.locked_angle_rad[i] = (i % 2 ? -1.0 : 1.0) * 0.5236;
  RotorModel rm = rotor();
  rm.speed_max_rad_s = 1400.0;
  Allocator alloc(radial_geometry(L, rm, 0.0));
  EXPECT_EQ(allocation_columns(alloc.geometry()), 6);
  AllocationResult r;
  const Wrench w{Vec3(1.0, -1.0, 44.0), Vec3(0.1, 0.0, 0.05)};
  ASSERT_TRUE(alloc.allocate(w, Vec6::Zero(), r));
  EXPECT_FALSE(r.below_idle);  // hover-like wrench needs only positive thrust
  EXPECT_LE((r.wrench_achieved.stacked() - w.stacked()).norm(), 1e-9 * w.stacked().norm());
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(r.tilt_rad[i], L.locked_angle_rad[i]);
}

TEST(Allocator, AllocateDoesNotAllocateHeap) {
  Allocator alloc(dodecacopter());
  AllocationResult r;
  test::HeapGuard guard;
  for (int k = 0; k < 100; ++k)
    alloc.allocate({Vec3(1.0 * k, 0, 44.0), Vec3(0, 0.01 * k, 0)}, Vec6::Ones(), r);
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace omav
