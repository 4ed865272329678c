#include "core/reference/state_on_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace omav {
namespace {

// Hand-derived: yawed +90° about z, flying along world +x at 1 m/s → in the body frame the
// velocity points along body −y; the body rate is copied.
TEST(StateOnReference, RotatesTheWorldVelocityIntoTheBodyFrame) {
  ReferencePoint r;
  r.p_W_m = Vec3(1.0, 2.0, 3.0);
  r.q_WB = Quat(Eigen::AngleAxisd(M_PI / 2.0, Vec3::UnitZ()));
  r.v_W_m_s = Vec3(1.0, 0.0, 0.0);
  r.w_B_rad_s = Vec3(0.1, -0.2, 0.3);
  const RigidBodyState x = state_on_reference(r);
  EXPECT_EQ(x.p_W_m, r.p_W_m);
  EXPECT_NEAR(x.q_WB.angularDistance(r.q_WB), 0.0, 1e-15);
  EXPECT_NEAR((x.v_B_m_s - Vec3(0.0, -1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((x.v_W_m_s() - r.v_W_m_s).norm(), 0.0, 1e-12);
  EXPECT_EQ(x.w_B_rad_s, r.w_B_rad_s);
}

}  // namespace
}  // namespace omav
