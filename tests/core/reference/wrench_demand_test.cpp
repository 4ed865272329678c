#include "core/reference/wrench_demand.hpp"

#include <gtest/gtest.h>

#include "core/reference/harmonic_reference.hpp"
#include "core/reference/state_on_reference.hpp"
#include "tests/support/reference_checks.hpp"

namespace omav {
namespace {

HarmonicReferenceParams figure8_fast() {  // config/omav.yaml scenarios.figure8-fast
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 5.0};
  p.position_m[1] = {0.0, 0.5, 2.5};
  p.position_m[2] = {1.0, 0.0, 5.0};
  p.euler_rad[0] = {0.0, 0.6, 5.0};
  p.euler_rad[1] = {0.0, 0.4, 2.0};
  p.euler_rad[2] = {0.0, 0.4, 2.5};
  return p;
}

// Independent check: the demanded wrench fed to the rigid-body model (eq. 4-5) on the state
// that sits on the sample reproduces the sample's acceleration and angular acceleration.
TEST(WrenchDemand, DrivesTheRigidBodyModelAlongTheReference) {
  const HarmonicReference ref(figure8_fast());
  const RigidBodyParams P = test::omav_model();
  for (double t : {1.0, 4.3, 7.9, 12.2}) {
    const ReferencePoint r = ref.evaluate(t);
    const WrenchDemand d = wrench_demand(P, r);
    const RigidBodyState x = state_on_reference(r);
    const Vec13 xd = rigid_body_derivative(P, x.packed(), {d.f_B_N, d.tau_B_Nm}, Disturbance{});
    // a_W = R (v̇_B + ω × v_B)
    const Vec3 a_W = r.q_WB * (Vec3(xd.segment<3>(3)) + x.w_B_rad_s.cross(x.v_B_m_s));
    EXPECT_LT((a_W - r.a_W_m_s2).norm(), 1e-10) << t;
    EXPECT_LT((Vec3(xd.segment<3>(10)) - r.wdot_B_rad_s2).norm(), 1e-10) << t;
    EXPECT_GT(r.a_W_m_s2.norm(), 0.1);  // not a trivial sample
  }
}

TEST(WrenchDemand, RatesAreTimeDerivativesOfTheWrench) {
  const HarmonicReference ref(figure8_fast());
  const RigidBodyParams P = test::omav_model();
  constexpr double h = 1e-5;
  for (double t : {1.0, 4.3, 7.9, 12.2}) {
    const WrenchDemand a = wrench_demand(P, ref.evaluate(t - h));
    const WrenchDemand b = wrench_demand(P, ref.evaluate(t));
    const WrenchDemand c = wrench_demand(P, ref.evaluate(t + h));
    EXPECT_LT(((c.f_B_N - a.f_B_N) / (2 * h) - b.fdot_B_N_s).norm(), 1e-5) << t;
    EXPECT_LT(((c.tau_B_Nm - a.tau_B_Nm) / (2 * h) - b.taudot_B_Nm_s).norm(), 1e-5) << t;
    EXPECT_GT(b.fdot_B_N_s.norm(), 1.0);
    EXPECT_GT(b.taudot_B_Nm_s.norm(), 0.01);
  }
}

TEST(WrenchDemand, HoverNeedsMgAlongBodyZ) {
  ReferencePoint r;
  const WrenchDemand d = wrench_demand(test::omav_model(), r);
  EXPECT_NEAR((d.f_B_N - Vec3(0, 0, 4.5 * 9.81)).norm(), 0.0, 1e-12);
  const BoundUse u = bound_use(d, test::omav_bounds(), 0.0);
  EXPECT_EQ(u.kind, BoundKind::kForce);
  EXPECT_EQ(u.axis, 2);
  EXPECT_NEAR(u.ratio, 4.5 * 9.81 / 90.0, 1e-12);
}

TEST(WrenchDemand, NegativeForceIsComparedWithTheLowerBound) {
  WrenchDemand d;
  d.f_B_N = Vec3(-30.0, 0.0, 0.0);
  WrenchBounds b = test::omav_bounds();
  b.f_min_B_N.x() = -20.0;
  const BoundUse u = bound_use(d, b, 0.0);
  EXPECT_EQ(u.kind, BoundKind::kForce);
  EXPECT_NEAR(u.ratio, 1.5, 1e-12);
  EXPECT_NEAR(u.limit, -20.0, 1e-12);
  d.taudot_B_Nm_s.y() = NAN;
  EXPECT_TRUE(std::isinf(bound_use(d, b, 0.0).ratio));
}

}  // namespace
}  // namespace omav
