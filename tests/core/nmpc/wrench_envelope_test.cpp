// The actuator envelope's rows (core/nmpc/wrench_envelope.hpp) against the allocator
// (core/allocation, eq. 7-8: an independent path to the unit thrusts and tilt rates), by
// finite differences, and in the NMPC: with the envelope the planned wrenches stay inside
// every unit's thrust and tilt-rate limits where the box alone plans beyond them.
#include "core/nmpc/wrench_envelope.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "core/allocation/allocator.hpp"
#include "core/allocation/radial_geometry.hpp"
#include "core/nmpc/nmpc_solver.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::nmpc {
namespace {

using Rows = Eigen::Matrix<double, kEnvelopeRows, 6>;
using RowVec = Eigen::Matrix<double, kEnvelopeRows, 1>;

PlatformGeometry hexa(double speed_min_rad_s = 0.0) {
  RotorModel rotor;  // k_f 1e-5, ω_max 1000: T_max = 2 · 10 N per unit
  rotor.speed_min_rad_s = speed_min_rad_s;
  return radial_geometry(RadialLayout{}, rotor, 3.0);
}

TEST(WrenchEnvelope, RowsAtTheLinearisationPointAreTheAllocatorsThrustAndTiltRate) {
  const PlatformGeometry g = hexa(300.0);  // idle 2 · 1e-5 · 300² = 1.8 N per unit
  EnvelopeOptions o;
  const WrenchEnvelope env = make_wrench_envelope(g, o);
  ASSERT_EQ(env.n_units, 6);
  EXPECT_DOUBLE_EQ(env.thrust_max_N[0], 20.0);
  EXPECT_DOUBLE_EQ(env.thrust_idle_N[0], 1.8);
  Allocator alloc(g);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    Vec6 w, wd;
    w << 8.0 * U(gen), 8.0 * U(gen), 44.0 + 20.0 * U(gen), 1.5 * U(gen), 1.5 * U(gen), 0.8 * U(gen);
    wd << 50.0 * U(gen), 50.0 * U(gen), 50.0 * U(gen), 5.0 * U(gen), 5.0 * U(gen), 5.0 * U(gen);
    AllocationResult r;
    ASSERT_TRUE(alloc.allocate(Wrench::from_stacked(w), wd, r));
    if (r.saturated) continue;
    Rows dx, du;
    RowVec lb, ub;
    envelope_rows(env, w, wd, true, true, dx, du, lb, ub);
    for (int i = 0; i < 6; ++i) {
      const double T = r.unit_thrust_N[static_cast<std::size_t>(i)];
      // Thrust row: bounds are the room from T to (1 − m) T_max and down to the idle thrust.
      EXPECT_NEAR(ub(i), (1.0 - o.thrust_margin) * 20.0 - T, 1e-9) << i;
      EXPECT_NEAR(lb(i), 1.8 - T, 1e-9) << i;
      // Its gradient is that of |x_i(w)| (finite differences through the allocator).
      for (int j = 0; j < 6; ++j) {
        Vec6 wp = w;
        wp(j) += 1e-6;
        AllocationResult rp;
        ASSERT_TRUE(alloc.allocate(Wrench::from_stacked(wp), wd, rp));
        const double dT = (rp.unit_thrust_N[static_cast<std::size_t>(i)] - T) / 1e-6;
        EXPECT_NEAR(dx(i, j), dT, 1e-4) << i << "," << j;
      }
      // Tilt-rate row: du·ẇ = α̇ T (eq. 8), bounds ±(1 − m) α̇_max T around it.
      const double ad = r.tilt_rate_rad_s[static_cast<std::size_t>(i)];
      EXPECT_NEAR(du.row(6 + i).dot(wd), ad * T, 1e-9 * (1.0 + std::abs(ad * T))) << i;
      const double lim = (1.0 - o.tilt_rate_margin) * 3.0 * T;
      EXPECT_NEAR(ub(6 + i), lim - ad * T, 1e-9) << i;
      EXPECT_NEAR(lb(6 + i), -lim - ad * T, 1e-9) << i;
      ++checked;
    }
    EXPECT_TRUE(dx.bottomRows<kEnvelopeRows - 6>().isZero());
    EXPECT_TRUE(du.topRows<6>().isZero());
    for (int r2 = 12; r2 < kEnvelopeRows; ++r2) {  // units 6, 7 do not exist: no bound
      EXPECT_TRUE(std::isinf(lb(r2)) && std::isinf(ub(r2)));
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(WrenchEnvelope, ZeroIdleThrustGivesNoLowerRowAndStageFlagsDropTheirRows) {
  const WrenchEnvelope env = make_wrench_envelope(hexa(0.0), EnvelopeOptions{});
  Vec6 w;
  w << 0.0, 0.0, 44.0, 0.0, 0.0, 0.0;
  Rows dx, du;
  RowVec lb, ub;
  envelope_rows(env, w, Vec6::Zero(), true, false, dx, du, lb, ub);
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isinf(lb(i)));
    EXPECT_NEAR(ub(i), 0.97 * 20.0 - 44.0 / 6.0, 1e-9);  // hover: T_i = mg/6 each
    EXPECT_TRUE(std::isinf(ub(6 + i)));                 // no input at this stage
  }
  envelope_rows(env, w, Vec6::Zero(), false, true, dx, du, lb, ub);
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isinf(ub(i)));  // x_0 is fixed: no thrust row
    EXPECT_NEAR(ub(6 + i), 0.9 * 3.0 * 44.0 / 6.0, 1e-9);
  }
}

// --- In the NMPC: a 10 kg vehicle (hover at 86 % of the units' maximum) told to move 1.5 m
// sideways: the box (40 N lateral, 115 N vertical) admits wrenches that no allocation can
// produce; the envelope's plan stays inside every unit's limits.

RigidBodyParams heavy_body() {
  RigidBodyParams rb;
  rb.mass_kg = 10.0;
  rb.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return rb;
}

class PoseReference final : public Reference {
 public:
  explicit PoseReference(const Vec3& p) : p_(p) {}
  ReferencePoint evaluate(double) const noexcept override {
    ReferencePoint r;
    r.p_W_m = p_;
    return r;
  }
  const char* name() const noexcept override { return "pose"; }

 private:
  Vec3 p_;
};

struct PlanCheck {
  double max_thrust_N{0.0};     // over the planned wrenches x_1..x_N, through A⁺ (eq. 7)
  double max_tilt_rate{0.0};    // over the planned (x_k, u_k), eq. 8
  std::size_t heap{0};
};

template <int NG>
PlanCheck plan(NmpcParams p) {
  const RigidBodyParams rb = heavy_body();
  const PlatformGeometry g = hexa();
  p.f_min_B_N = Vec3(-40.0, -40.0, -115.0);
  p.f_max_B_N = Vec3(40.0, 40.0, 115.0);
  p.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  p.envelope = make_wrench_envelope(g, EnvelopeOptions{});
  auto s = std::make_unique<NmpcSolver<20, NG>>(p, rb);
  const PoseReference ref(Vec3(1.5, -1.0, 1.0));
  RigidBodyState st;
  st.p_W_m = Vec3(0.0, 0.0, 1.0);
  const VecX x0 = pack_state(hover_wrench(rb, Quat::Identity()), st);
  s->reset(0.0, x0, ref);
  Allocator alloc(g);
  PlanCheck c;
  omav::test::HeapGuard guard;
  for (int it = 0; it < 8; ++it) {  // SQP iterations on the same x0: the plan converges
    const NmpcInfo info = s->feedback(x0);
    EXPECT_NE(info.status, NmpcStatus::kQpFailed);
    s->linearise();
  }
  c.heap = guard.count();
  for (int k = 1; k <= 20; ++k) {
    const Vec6 w = s->x(k).template head<6>();
    const Vec6 wd = k < 20 ? Vec6(s->u(k)) : Vec6(Vec6::Zero());
    const auto X = (alloc.A_pinv() * w).eval();
    const auto Xd = (alloc.A_pinv() * wd).eval();
    for (int i = 0; i < 6; ++i) {
      const double fl = X(2 * i), fv = X(2 * i + 1);
      const double T = std::hypot(fl, fv);
      c.max_thrust_N = std::max(c.max_thrust_N, T);
      if (k < 20 && T > 1.0)
        c.max_tilt_rate = std::max(c.max_tilt_rate,
                                   std::abs(Xd(2 * i) * fv - fl * Xd(2 * i + 1)) / (T * T));
    }
  }
  return c;
}

TEST(WrenchEnvelope, NmpcPlanStaysInsideEveryUnitsLimitsWhereTheBoxPlansBeyondThem) {
  NmpcParams p;
  p.q_position = Vec3(2000.0, 2000.0, 30000.0);
  p.q_velocity = Vec3(50.0, 50.0, 200.0);
  p.q_attitude = Vec3::Constant(5000.0);
  p.q_rate = Vec3::Constant(50.0);
  p.qp_max_iterations = 60;
  p.wrench_constraints = WrenchConstraints::kBox;
  const PlanCheck box = plan<0>(p);
  p.wrench_constraints = WrenchConstraints::kEnvelope;
  const PlanCheck env = plan<kEnvelopeRows>(p);
  std::printf("planned max unit thrust: box %.2f N, envelope %.2f N (max 20 N); max tilt rate "
              "box %.2f, envelope %.2f rad/s (max 3)\n",
              box.max_thrust_N, env.max_thrust_N, box.max_tilt_rate, env.max_tilt_rate);
  EXPECT_GT(box.max_thrust_N, 20.5);  // the box alone plans what the rotors cannot do
  // Tangent half-planes at (1 − 0.03) T_max, re-linearised: the converged plan is inside.
  EXPECT_LE(env.max_thrust_N, 20.0);
  EXPECT_LE(env.max_tilt_rate, 3.0);
  EXPECT_EQ(env.heap, 0u);
}

}  // namespace
}  // namespace omav::nmpc
