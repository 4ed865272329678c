// nav_msgs/Odometry -> StateMeasurement (drivers/dds/odometry_conversion.hpp) without DDS:
// REP 105's body-frame twist, a world-frame source converted explicitly, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivers/dds/odometry_conversion.hpp"

namespace omav::dds {
namespace {

nav_msgs_msg_dds__Odometry_ odom(const Vec3& p, const Quat& q, const Vec3& lin, const Vec3& ang) {
  nav_msgs_msg_dds__Odometry_ m{};
  m.header.stamp.sec = 12;
  m.header.stamp.nanosec = 345000000u;
  m.pose.pose.position = {p.x(), p.y(), p.z()};
  m.pose.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  m.twist.twist.linear = {lin.x(), lin.y(), lin.z()};
  m.twist.twist.angular = {ang.x(), ang.y(), ang.z()};
  return m;
}

// 90° about world x: body y points along world z, body z along world −y.
const Quat kRollLeft(Eigen::AngleAxisd(M_PI / 2.0, Vec3::UnitX()));

TEST(OdometryConversion, Rep105TwistIsTheBodyTwistAsIs) {
  const auto m = odom(Vec3(1, 2, 3), kRollLeft, Vec3(0.0, 1.0, 0.0), Vec3(0.0, 0.0, 0.2));
  OdometrySample s;
  ASSERT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNone);
  EXPECT_EQ(s.sender_stamp_ns, 12345000000);
  EXPECT_TRUE(s.m.valid);
  EXPECT_EQ(s.m.stamp_ns, 0);  // the caller maps the sender's clock
  EXPECT_EQ(s.m.x.p_W_m, Vec3(1, 2, 3));
  EXPECT_NEAR(s.m.x.q_WB.angularDistance(kRollLeft), 0.0, 1e-15);
  EXPECT_NEAR((s.m.x.v_B_m_s - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.m.x.w_B_rad_s - Vec3(0, 0, 0.2)).norm(), 0.0, 1e-15);
  // Body y is world z: the vehicle climbs at 1 m/s.
  EXPECT_NEAR((s.m.x.v_W_m_s() - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(OdometryConversion, WorldFrameTwistIsRotatedIntoTheBody) {
  // R = R_x(90°) = [[1,0,0],[0,0,−1],[0,1,0]]: world z is body y, so climbing at 1 m/s is
  // moving along body y, and a world yaw rate 0.2 rad/s about z is a body rate about +y.
  const auto m = odom(Vec3::Zero(), kRollLeft, Vec3(0.0, 0.0, 1.0), Vec3(0.0, 0.0, 0.2));
  OdometryParams p;
  p.twist_frame = TwistFrame::kParent;
  OdometrySample s;
  ASSERT_EQ(odometry_to_sample(m, p, s), OdometryError::kNone);
  EXPECT_NEAR((s.m.x.v_B_m_s - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.m.x.w_B_rad_s - Vec3(0, 0.2, 0)).norm(), 0.0, 1e-15);
}

TEST(OdometryConversion, RefusalsLeaveTheOutputUntouched) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  OdometrySample s;
  s.sender_stamp_ns = 77;
  auto m = odom(Vec3(nan, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNonFinite);
  m = odom(Vec3::Zero(), Quat::Identity(), Vec3(0, 0, std::numeric_limits<double>::infinity()), Vec3::Zero());
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNonFinite);
  m = odom(Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3(nan, 0, 0));
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNonFinite);
  m = odom(Vec3::Zero(), Quat(1.01, 0, 0, 0), Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kQuaternionNotUnit);
  m = odom(Vec3::Zero(), Quat(0, 0, 0, 0), Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kQuaternionNotUnit);
  m = odom(Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3::Zero());
  m.header.stamp.nanosec = 1000000000u;
  EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kBadStamp);
  EXPECT_EQ(s.sender_stamp_ns, 77);
  EXPECT_FALSE(s.m.valid);
}

TEST(OdometryConversion, StateToOdometryAndBackIsTheIdentity) {
  RigidBodyState x;
  x.p_W_m = Vec3(0.3, -1.2, 2.0);
  x.q_WB = Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  x.v_B_m_s = Vec3(0.1, 0.2, -0.3);
  x.w_B_rad_s = Vec3(-0.5, 0.25, 1.0);
  char world[] = "world", body[] = "base_link";
  nav_msgs_msg_dds__Odometry_ m;
  odometry_from_state(x, -1, world, body, m);  // −1 ns: sec −1, nanosec 999999999
  EXPECT_EQ(m.header.stamp.sec, -1);
  EXPECT_EQ(m.header.stamp.nanosec, 999999999u);
  OdometrySample s;
  ASSERT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNone);
  EXPECT_EQ(s.sender_stamp_ns, -1);
  EXPECT_NEAR((s.m.x.packed() - x.packed()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace omav::dds
