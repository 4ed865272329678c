#include "core/control/pd_controller.hpp"

#include <gtest/gtest.h>

#include "core/reference/harmonic_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav {
namespace {

RigidBodyParams model() {
  RigidBodyParams P;
  P.mass_kg = 4.5;
  P.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return P;
}

HarmonicReferenceParams figure8() {
  HarmonicReferenceParams p;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return p;
}

TEST(PdController, OnTheReferenceGivesTheInverseDynamicsWrench) {
  // With zero error, the PD output must be exactly the wrench that makes the rigid body of
  // eq. (4)-(5) follow the reference: its v̇ and ω̇ equal the reference's.
  const RigidBodyParams P = model();
  const HarmonicReference ref(figure8());
  PdController pd(P, PdGains{}, WrenchLimits{});
  for (double t : {1.0, 4.0, 9.5, 17.0}) {
    const ReferencePoint r = ref.evaluate(t);
    ControllerInput in;
    in.t_s = t;
    in.ref = &ref;
    in.x.p_W_m = r.p_W_m;
    in.x.q_WB = r.q_WB;
    in.x.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
    in.x.w_B_rad_s = r.w_B_rad_s;
    WrenchTrajectory out;
    ASSERT_EQ(pd.compute(in, out), ControllerStatus::kOk);
    const Vec13 xdot = rigid_body_derivative(P, in.x.packed(), out.w0, {});
    // World acceleration: d/dt(R v_B) = R (v̇_B + ω × v_B).
    const Vec3 a_W = r.q_WB * (Vec3(xdot.segment<3>(3)) + in.x.w_B_rad_s.cross(in.x.v_B_m_s));
    EXPECT_LT((a_W - r.a_W_m_s2).norm(), 1e-10) << t;
    EXPECT_LT((Vec3(xdot.segment<3>(10)) - r.wdot_B_rad_s2).norm(), 1e-10) << t;
  }
}

TEST(PdController, PositionErrorPushesBack) {
  const HarmonicReference ref(HarmonicReferenceParams{});
  PdController pd(model(), PdGains{}, WrenchLimits{});
  ControllerInput in;
  in.ref = &ref;
  in.x.p_W_m = Vec3(0.1, 0.0, 0.0);  // 10 cm +x of the hover point (origin)
  WrenchTrajectory out;
  ASSERT_EQ(pd.compute(in, out), ControllerStatus::kOk);
  EXPECT_NEAR(out.w0.f_B_N.x(), -4.5 * 16.0 * 0.1, 1e-12);
  EXPECT_NEAR(out.w0.f_B_N.z(), 4.5 * 9.81, 1e-12);
}

TEST(PdController, YawErrorGivesCorrectingTorque) {
  const HarmonicReference ref(HarmonicReferenceParams{});
  PdController pd(model(), PdGains{}, WrenchLimits{});
  ControllerInput in;
  in.ref = &ref;
  in.x.q_WB = quat_from_euler_zyx(0.1, 0.0, 0.0);
  WrenchTrajectory out;
  ASSERT_EQ(pd.compute(in, out), ControllerStatus::kOk);
  // e_R = 2 sin(0.05) z, τ_z = −J_zz k_p e_R.
  EXPECT_NEAR(out.w0.tau_B_Nm.z(), -0.18 * 100.0 * 2.0 * std::sin(0.05), 1e-12);
}

TEST(PdController, SaturatesToTheWrenchLimits) {
  const HarmonicReference ref(HarmonicReferenceParams{});
  WrenchLimits lim;
  lim.f_max_B_N = Vec3(5.0, 5.0, 60.0);
  lim.tau_max_B_Nm = Vec3::Constant(0.5);
  PdController pd(model(), PdGains{}, lim);
  ControllerInput in;
  in.ref = &ref;
  in.x.p_W_m = Vec3(10.0, 0.0, 0.0);
  in.x.q_WB = quat_from_euler_zyx(1.0, 0.0, 0.0);
  WrenchTrajectory out;
  ASSERT_EQ(pd.compute(in, out), ControllerStatus::kOk);
  EXPECT_LE(out.w0.f_B_N.cwiseAbs().maxCoeff(), 60.0);
  EXPECT_NEAR(std::abs(out.w0.f_B_N.x()), 5.0, 1e-12);
  EXPECT_NEAR(std::abs(out.w0.tau_B_Nm.z()), 0.5, 1e-12);
}

TEST(PdController, NanStateIsRejected) {
  const HarmonicReference ref(HarmonicReferenceParams{});
  PdController pd(model(), PdGains{}, WrenchLimits{});
  ControllerInput in;
  in.ref = &ref;
  in.x.p_W_m.x() = NAN;
  WrenchTrajectory out;
  EXPECT_EQ(pd.compute(in, out), ControllerStatus::kInvalidInput);
  EXPECT_FALSE(out.valid);
}

TEST(PdController, ComputeDoesNotAllocate) {
  const HarmonicReference ref(figure8());
  PdController pd(model(), PdGains{}, WrenchLimits{});
  ControllerInput in;
  in.ref = &ref;
  WrenchTrajectory out;
  test::HeapGuard guard;
  for (int k = 0; k < 50; ++k) {
    in.t_s = 0.1 * k;
    pd.compute(in, out);
  }
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace omav
