#include "core/allocation/min_power_allocation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RotorModel rotor() {
  RotorModel r;
  r.thrust_coeff_N_s2 = 1.0e-5;  // 10 N per rotor at 1000 rad/s, 20 N per coaxial unit
  r.drag_coeff_Nm_s2 = 1.6e-7;
  r.speed_min_rad_s = 0.0;
  r.speed_max_rad_s = 1000.0;
  return r;
}
PlatformGeometry dodecacopter() { return radial_geometry(RadialLayout{}, rotor(), 3.0); }

AllocationParams min_power(double period_s = 0.005) {
  AllocationParams p;
  p.method = AllocationMethod::kMinPower;
  p.min_power.period_s = period_s;
  return p;
}

// Shaft power of the rotor speeds that X commands, computed here from the physics
// (P = k_m ω³, ω = √(T_i / (n_i k_f))), not from the allocation's objective.
double shaft_power_W(const PlatformGeometry& g, const AllocVector& X) {
  double P = 0.0;
  int c = 0;
  for (int i = 0; i < g.n_units; ++i) {
    const TiltUnit& u = g.units[static_cast<std::size_t>(i)];
    const double T = u.tilt_locked ? std::max(0.0, X(c)) : std::hypot(X(c), X(c + 1));
    c += u.tilt_locked ? 1 : 2;
    const double om = std::sqrt(T / (u.rotors * g.rotor.thrust_coeff_N_s2));
    P += u.rotors * g.rotor.drag_coeff_Nm_s2 * om * om * om;
  }
  return P;
}

// An independent minimiser of the physical shaft power over X0 + N z: compass search along
// ±N's columns with halving steps (derivative-free, converges on a smooth convex function).
AllocVector compass_minimum(const PlatformGeometry& g, const NullBasis& N, const AllocVector& X0) {
  NullVector z = NullVector::Zero(N.cols());
  double best = shaft_power_W(g, X0);
  for (double step = 2.0; step > 1e-9; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int j = 0; j < N.cols(); ++j)
        for (double s : {step, -step}) {
          NullVector zt = z;
          zt(j) += s;
          const double P = shaft_power_W(g, X0 + N * zt);
          if (P < best) {
            best = P;
            z = zt;
            improved = true;
          }
        }
    }
  }
  return X0 + N * z;
}

AllocVector X_of(const Allocator& a, const AllocationResult& r) {
  AllocVector X(allocation_columns(a.geometry()));
  for (int i = 0; i < a.geometry().n_units; ++i) {
    const auto u = static_cast<std::size_t>(i);
    X(2 * i) = r.unit_thrust_N[u] * std::sin(r.tilt_rad[u]);
    X(2 * i + 1) = r.unit_thrust_N[u] * std::cos(r.tilt_rad[u]);
  }
  return X;
}

Wrench random_wrench(std::mt19937& rng) {
  std::uniform_real_distribution<double> f(-25.0, 25.0), fz(30.0, 80.0), t(-4.0, 4.0), tz(-2.5, 2.5);
  return Wrench{Vec3(f(rng), f(rng), fz(rng)), Vec3(t(rng), t(rng), tz(rng))};
}

TEST(MinPowerAllocation, NullBasisIsOrthonormalAndInTheKernelOfA) {
  const PlatformGeometry g = dodecacopter();
  const Allocator a(g);
  const MinPowerAllocation mp(g, a.A(), MinPowerParams{});
  ASSERT_EQ(mp.null_dim(), 6);  // 12 columns, rank 6
  const Eigen::MatrixXd A = a.A(), N = mp.N();  // dynamic copies (test code)
  EXPECT_LE((A * N).norm(), 1e-12);
  EXPECT_LE((N.transpose() * N - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-12);
}

TEST(MinPowerAllocation, ObjectiveGradientAndHessianMatchCentralDifferences) {
  for (bool locked : {false, true}) {
    PlatformGeometry g = dodecacopter();
    if (locked) {  // two fixed units: scalar columns next to pairs
      g.units[1].tilt_locked = true;
      g.units[4].tilt_locked = true;
    }
    const Allocator a(g);
    MinPowerAllocation mp(g, a.A(), MinPowerParams{});
    mp.set_exact_hessian(true);  // the floor's tangential term too (Newton uses its PSD part)
    const int m = static_cast<int>(a.A().cols());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> x(-25.0, 25.0);
    for (int k = 0; k < 20; ++k) {
      AllocVector X(m);
      for (int j = 0; j < m; ++j) X(j) = x(rng);  // includes units above the 19 N cap and < 0
      if (k % 2 == 1) X.segment(0, 2) *= 0.05;      // and a unit below the 2 N floor
      AllocVector grad(m);
      AllocSquare hess(m, m);
      mp.objective(X, &grad, &hess);
      const double h = 1e-5;
      for (int j = 0; j < m; ++j) {
        AllocVector Xp = X, Xm = X;
        Xp(j) += h;
        Xm(j) -= h;
        const double fd = (mp.objective(Xp, nullptr, nullptr) - mp.objective(Xm, nullptr, nullptr)) / (2 * h);
        EXPECT_NEAR(grad(j), fd, 1e-5 * (1.0 + std::abs(fd))) << "locked " << locked << " column " << j;
        AllocVector gp(m), gm(m);
        mp.objective(Xp, &gp, nullptr);
        mp.objective(Xm, &gm, nullptr);
        const AllocVector hcol = (gp - gm) / (2 * h);
        EXPECT_LE((hess.col(j) - hcol).norm(), 1e-4 * (1.0 + hcol.norm())) << "locked " << locked << " column " << j;
      }
    }
  }
}

TEST(MinPowerAllocation, ConvergesToTheIndependentMinimumOfShaftPowerAndKeepsTheWrenchExact) {
  const PlatformGeometry g = dodecacopter();
  std::mt19937 rng(11);
  int compared = 0;
  double saving_sum = 0.0;
  std::vector<double> power_saving, w2_saving;
  for (int k = 0; k < 40; ++k) {
    const Wrench w = random_wrench(rng);
    Allocator pinv(g);
    Allocator mp(g, min_power());
    AllocationResult rp, rm;
    ASSERT_TRUE(pinv.allocate(w, Vec6::Zero(), rp));
    if (rp.saturated) continue;  // compared where both are exact
    for (int t = 0; t < 3000; ++t) ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), rm));
    ASSERT_FALSE(rm.saturated);
    // The wrench is exact: the forward model from the commanded speeds and tilts.
    EXPECT_LE((rm.wrench_achieved.stacked() - w.stacked()).norm(), 1e-9 * w.stacked().norm());
    const AllocVector X0 = pinv.A_pinv() * w.stacked();
    const AllocVector X_ref = compass_minimum(g, mp.min_power()->N(), X0);
    // Where the unconstrained optimum puts a unit above the thrust cap (0.95 of its maximum)
    // the allocation keeps the margin instead: compared where the cap is not active.
    // Likewise below the thrust floor (0.1 of the maximum: 2 N).
    double T_max_ref = 0.0, T_min_ref = 1e9;
    for (int i = 0; i < 6; ++i) {
      const double T = std::hypot(X_ref(2 * i), X_ref(2 * i + 1));
      T_max_ref = std::max(T_max_ref, T);
      T_min_ref = std::min(T_min_ref, T);
    }
    if (T_max_ref > 0.95 * 20.0 || T_min_ref < 0.1 * 20.0) continue;
    const double P_ref = shaft_power_W(g, X_ref);
    const double P_mp = shaft_power_W(g, X_of(mp, rm));
    EXPECT_NEAR(rm.rotor_power_W, P_mp, 1e-9 * P_mp);
    // Within 1e-5 of the independent minimum (ε = 0.05 N smoothing moves it by less).
    EXPECT_LE(P_mp, P_ref * (1.0 + 1e-5)) << "wrench " << k;
    EXPECT_GE(P_mp, P_ref * (1.0 - 1e-5)) << "wrench " << k;
    EXPECT_LE(P_mp, rp.rotor_power_W * (1.0 + 1e-12)) << "never more than the pseudo-inverse";
    saving_sum += 1.0 - P_mp / rp.rotor_power_W;
    power_saving.push_back(1.0 - P_mp / rp.rotor_power_W);
    // Σ ω² (∝ Σ T_i / n_i k_f: the paper's rotor-speed measure), from the commanded speeds.
    auto sum_w2 = [](const AllocationResult& r) {
      double s2 = 0.0;
      for (double w_rad_s : r.rotor_speed_rad_s) s2 += w_rad_s * w_rad_s;
      return s2;
    };
    w2_saving.push_back(1.0 - sum_w2(rm) / sum_w2(rp));
    ++compared;
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("min-power vs pseudo-inverse: %d wrenches, mean shaft-power saving %.3f %%\n", compared,
              100.0 * saving_sum / compared);
  std::printf("  shaft power: median saving %.3f %%, largest %.3f %%, smallest %.3f %%\n",
              100.0 * median(power_saving), 100.0 * *std::max_element(power_saving.begin(), power_saving.end()),
              100.0 * *std::min_element(power_saving.begin(), power_saving.end()));
  std::printf("  sum omega^2: median saving %.3f %%, largest %.3f %%, smallest %.3f %%\n",
              100.0 * median(w2_saving), 100.0 * *std::max_element(w2_saving.begin(), w2_saving.end()),
              100.0 * *std::min_element(w2_saving.begin(), w2_saving.end()));
  // Σ ω² is not what is minimised, but at the power optimum it drops too (Σ T^{3/2} and Σ T
  // move together near hover): the median saving is positive.
  EXPECT_GT(median(w2_saving), 0.0);
  EXPECT_GE(compared, 20);
  EXPECT_GT(saving_sum / compared, 1e-4);  // the optimum is not the pseudo-inverse
}

TEST(MinPowerAllocation, NewtonReachesTheOptimumInAFewStepsWhenTheRateAllowsIt) {
  // One call from z = 0 with the rate limit out of the way (dt = 1 s), compared with 3000 ticks
  // of the real-time setting. Where no unit ends at the thrust floor the objective is smooth and
  // convex and the damped Newton steps converge quadratically: 4 steps reach 1e-7. Where a unit
  // ends at the floor, Newton uses the floor's Gauss-Newton Hessian (its exact one is
  // indefinite) and converges linearly (≈ 10× per step measured): 12 steps reach 1e-7. Which
  // random wrenches put a unit at the floor differs between x86-64 and aarch64 (libm rounding).
  const PlatformGeometry g = dodecacopter();
  std::mt19937 rng(13);
  int smooth = 0;
  for (int k = 0; k < 20; ++k) {
    const Wrench w = random_wrench(rng);
    Allocator slow(g, min_power());
    AllocationResult rs;
    for (int t = 0; t < 3000; ++t) ASSERT_TRUE(slow.allocate(w, Vec6::Zero(), rs));
    if (rs.saturated) continue;
    // At the floor: a unit within 1 % of min(0.1 T_max, half the mean unit thrust of A⁺w).
    const AllocVector X = X_of(slow, rs);
    const AllocVector X0 = slow.A_pinv() * w.stacked();
    double mean_T0 = 0.0;
    for (int i = 0; i < 6; ++i) mean_T0 += std::hypot(X0(2 * i), X0(2 * i + 1)) / 6.0;
    const double floor_N = std::min(0.1 * 20.0, 0.5 * mean_T0);
    bool at_floor = false;
    for (int i = 0; i < 6; ++i) at_floor |= std::hypot(X(2 * i), X(2 * i + 1)) < 1.01 * floor_N;
    AllocationParams one = min_power(1.0);
    one.min_power.null_tilt_rate_fraction = 1.0;
    one.min_power.newton_iterations = at_floor ? 12 : 4;
    Allocator fast(g, one);
    AllocationResult rf;
    ASSERT_TRUE(fast.allocate(w, Vec6::Zero(), rf));
    EXPECT_NEAR(rf.rotor_power_W, rs.rotor_power_W, 1e-7 * rs.rotor_power_W)
        << "wrench " << k << (at_floor ? " (a unit at the floor)" : "");
    smooth += at_floor ? 0 : 1;
  }
  EXPECT_GE(smooth, 10);
}

TEST(MinPowerAllocation, HoverIsThePseudoInverseByHandDerivation) {
  // Symmetric hover: every unit vertical with m g / 6; nothing in the null space helps.
  const PlatformGeometry g = dodecacopter();
  Allocator mp(g, min_power());
  const Wrench w{Vec3(0, 0, 4.5 * 9.81), Vec3::Zero()};
  AllocationResult r;
  for (int t = 0; t < 200; ++t) ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), r));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.unit_thrust_N[static_cast<std::size_t>(i)], 4.5 * 9.81 / 6.0, 1e-9);
    EXPECT_NEAR(r.tilt_rad[static_cast<std::size_t>(i)], 0.0, 1e-9);
  }
  EXPECT_LE(mp.min_power()->z().norm(), 1e-9);
}

TEST(MinPowerAllocation, NullSpaceMotionUsesAtMostItsShareOfTheServoRate) {
  // Constant wrench, z starting at 0 (the pseudo-inverse): every tilt change is the null
  // space's, and each tick's stays within null_tilt_rate_fraction · α̇_max · dt.
  const PlatformGeometry g = dodecacopter();
  const AllocationParams p = min_power(0.005);
  const double max_step = p.min_power.null_tilt_rate_fraction * g.tilt_rate_limit_rad_s * p.min_power.period_s;
  std::mt19937 rng(5);
  int limited_runs = 0;
  for (int k = 0; k < 10; ++k) {
    const Wrench w = random_wrench(rng);
    Allocator mp(g, p);
    AllocationResult r, prev;
    ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), prev));
    double worst = 0.0;
    for (int t = 0; t < 600; ++t) {
      ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), r));
      for (int i = 0; i < 6; ++i) {
        const auto u = static_cast<std::size_t>(i);
        worst = std::max(worst, std::abs(r.tilt_rad[u] - prev.tilt_rad[u]));
      }
      prev = r;
    }
    EXPECT_LE(worst, max_step * (1.0 + 1e-9)) << "wrench " << k;
    if (mp.min_power()->rate_limited_ticks() > 0) ++limited_runs;
  }
  EXPECT_GE(limited_runs, 1);  // the limit was exercised, not vacuous
}

TEST(MinPowerAllocation, ThrustCapAvoidsSaturationWhereThePseudoInverseSaturates) {
  // Wrenches near the envelope: the null space can move thrust off a unit at its maximum.
  const PlatformGeometry g = dodecacopter();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> f(-30.0, 30.0), fz(60.0, 100.0), t(-6.0, 6.0), tz(-4.0, 4.0);
  int pinv_sat = 0, mp_sat = 0, mp_sat_only = 0;
  for (int k = 0; k < 200; ++k) {
    const Wrench w{Vec3(f(rng), f(rng), fz(rng)), Vec3(t(rng), t(rng), tz(rng))};
    Allocator pinv(g), mp(g, min_power());
    AllocationResult rp, rm;
    ASSERT_TRUE(pinv.allocate(w, Vec6::Zero(), rp));
    for (int s = 0; s < 1500; ++s) ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), rm));
    pinv_sat += rp.saturated;
    mp_sat += rm.saturated;
    if (rm.saturated && !rp.saturated) ++mp_sat_only;
    // Saturated or not, the direction is kept and the reduction is never larger.
    EXPECT_GE(rm.scale, rp.scale - 1e-12);
    EXPECT_LE((rm.wrench_achieved.stacked() - rm.scale * w.stacked()).norm(), 1e-8 * w.stacked().norm());
  }
  std::printf("near the envelope: pseudo-inverse saturated %d of 200, min-power %d\n", pinv_sat, mp_sat);
  EXPECT_GT(pinv_sat, 20);
  EXPECT_LE(2 * mp_sat, pinv_sat);  // measured 20 vs 89
  EXPECT_EQ(mp_sat_only, 0);
}

TEST(MinPowerAllocation, ThrustFloorKeepsEveryTiltingUnitLoaded) {
  // The pseudo-inverse leaves units that cannot help near zero thrust (a pure lateral force
  // along an arm: the units on that arm tilt about it and cannot push along it); their tilt
  // is then undefined. The floor (0.1 of 20 N, at most half the mean unit thrust) keeps each
  // above it through the null space.
  const PlatformGeometry g = dodecacopter();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> f(-30.0, 30.0), t(-2.0, 2.0);
  int pinv_below = 0, checked = 0;
  for (int k = 0; k < 60; ++k) {
    // Wrenches of a steep attitude: weight mostly along the body x axis (arm 0's axis).
    const Wrench w{Vec3(30.0 + 0.5 * f(rng), 0.3 * f(rng), 0.3 * f(rng)), Vec3(t(rng), t(rng), t(rng))};
    Allocator pinv(g), mp(g, min_power());
    AllocationResult rp, rm;
    ASSERT_TRUE(pinv.allocate(w, Vec6::Zero(), rp));
    for (int s = 0; s < 1500; ++s) ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), rm));
    if (rm.saturated) continue;
    ++checked;
    double min_p = 1e9, min_m = 1e9, mean_p = 0.0;
    for (int i = 0; i < 6; ++i) {
      min_p = std::min(min_p, rp.unit_thrust_N[static_cast<std::size_t>(i)]);
      min_m = std::min(min_m, rm.unit_thrust_N[static_cast<std::size_t>(i)]);
      mean_p += rp.unit_thrust_N[static_cast<std::size_t>(i)] / 6.0;
    }
    const double floor_N = std::min(2.0, 0.5 * mean_p);  // the floor is at most half the mean
    if (min_p < floor_N) ++pinv_below;
    EXPECT_GE(min_m, 0.95 * floor_N) << "wrench " << k;
    EXPECT_LE((rm.wrench_achieved.stacked() - w.stacked()).norm(), 1e-9 * w.stacked().norm());
  }
  EXPECT_GE(checked, 40);
  EXPECT_GE(pinv_below, 20);  // the case exists: the pseudo-inverse unloads units
}

TEST(MinPowerAllocation, ASmallTotalThrustIsNotTurnedIntoInternalForces) {
  // Spin-up / touchdown: a light wrench (about 1 N per unit). The floor shrinks to half the
  // mean unit thrust of A⁺w, so no unit is loaded against another: the summed unit thrust stays
  // the pseudo-inverse's (a 2 N floor would add internal forces: ≥ 12 N in all).
  const PlatformGeometry g = dodecacopter();
  for (const Wrench& w : {Wrench{Vec3(0.5, -0.3, 6.0), Vec3(0.1, -0.05, 0.05)},
                          Wrench{Vec3(-0.2, 0.4, 3.0), Vec3(-0.05, 0.08, 0.0)}}) {
    Allocator pinv(g), mp(g, min_power());
    AllocationResult rp, rm;
    ASSERT_TRUE(pinv.allocate(w, Vec6::Zero(), rp));
    for (int t = 0; t < 1500; ++t) ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), rm));
    double sum_p = 0.0, sum_m = 0.0;
    for (int i = 0; i < 6; ++i) {
      sum_p += rp.unit_thrust_N[static_cast<std::size_t>(i)];
      sum_m += rm.unit_thrust_N[static_cast<std::size_t>(i)];
    }
    EXPECT_LE(sum_m, 1.02 * sum_p) << w.f_B_N.transpose();
    EXPECT_LE((rm.wrench_achieved.stacked() - w.stacked()).norm(), 1e-9 * w.stacked().norm());
  }
}

TEST(MinPowerAllocation, AllocateDoesNotAllocateHeap) {
  const PlatformGeometry g = dodecacopter();
  Allocator mp(g, min_power());
  std::mt19937 rng(2);
  AllocationResult r;
  const test::HeapGuard guard;
  for (int k = 0; k < 200; ++k) mp.allocate(random_wrench(rng), Vec6::Zero(), r);
  EXPECT_EQ(guard.count(), 0u);
}

TEST(MinPowerAllocation, NonFiniteWrenchIsRejectedAndTheNextTickIsFinite) {
  const PlatformGeometry g = dodecacopter();
  Allocator mp(g, min_power());
  AllocationResult r;
  const Wrench w{Vec3(3, -2, 50), Vec3(0.5, 0.2, -0.3)};
  ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), r));
  const AllocationResult before = r;
  EXPECT_FALSE(mp.allocate(Wrench{Vec3(NAN, 0, 40), Vec3::Zero()}, Vec6::Zero(), r));
  EXPECT_EQ(r.tilt_rad, before.tilt_rad);
  ASSERT_TRUE(mp.allocate(w, Vec6::Zero(), r));
  EXPECT_TRUE(mp.min_power()->z().allFinite());
}

TEST(MinPowerAllocation, GeometryWithoutNullSpaceAndBadParametersAreRefused) {
  RadialLayout L;
  L.rotors_per_unit = 1;
  L.alternate_spin = true;
  L.tilt_locked = true;  // fixed hexacopter: 6 columns, no null space
  for (int i = 0; i < 6; ++i) L.locked_angle_rad[static_cast<std::size_t>(i)] = (i % 2 ? 0.3 : -0.3);
  const PlatformGeometry fixed = radial_geometry(L, rotor(), 3.0);
  EXPECT_THROW(Allocator(fixed, min_power()), std::invalid_argument);
  EXPECT_NO_THROW(Allocator(fixed, AllocationParams{}));
  AllocationParams bad = min_power();
  bad.min_power.smoothing_N = 0.0;
  EXPECT_THROW(Allocator(dodecacopter(), bad), std::invalid_argument);
  bad = min_power();
  bad.min_power.null_tilt_rate_fraction = 1.5;
  EXPECT_THROW(Allocator(dodecacopter(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace omav
