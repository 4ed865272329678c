// MultiDOFJointTrajectory -> TrajectorySample points (drivers/dds/trajectory_conversion.hpp):
// the field mapping with hand-derived values, and each refusal with its name and point.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "drivers/dds/trajectory_conversion.hpp"
#include "tests/drivers/dds/msg_builders.hpp"

namespace omav::dds {
namespace {

using test::line_specs;
using test::TrajectoryMsgBuilder;
using test::TrajPointSpec;

constexpr const char* kTopic = "rt/omav/command/trajectory";

struct Converted {
  TrajectoryConversion c;
  std::vector<TrajectorySample> out;
};

Converted convert(const std::vector<TrajPointSpec>& specs, std::size_t capacity = 0) {
  TrajectoryMsgBuilder b(specs);
  Converted r;
  r.out.resize(capacity > 0 ? capacity : std::max<std::size_t>(specs.size(), 1));
  r.c = trajectory_from_msg(b.msg(), r.out.data(), r.out.size());
  return r;
}

TEST(TrajectoryConversion, PointsMapFieldByFieldWithTheBodyRateRotatedIntoTheBody) {
  const auto specs = line_specs(20, true);
  const Converted r = convert(specs);
  ASSERT_TRUE(r.c.ok()) << describe(r.c, kTopic);
  EXPECT_EQ(r.c.n, 20u);
  EXPECT_TRUE(r.c.columns.velocity);
  EXPECT_TRUE(r.c.columns.body_rate);
  EXPECT_FALSE(r.c.columns.acceleration);
  for (std::size_t i = 0; i < 20; ++i) {
    const TrajectorySample& s = r.out[i];
    const double t = 0.1 * static_cast<double>(i);
    const double psi = 0.05 * static_cast<double>(i);
    EXPECT_NEAR(s.t_s, t, 1e-9);
    EXPECT_NEAR((s.p_W_m - Vec3(0.5 * t, -0.25 * t, 1.0 + 0.1 * t)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(s.q_WB.angularDistance(Quat(Eigen::AngleAxisd(psi, Vec3::UnitZ()))), 0.0, 1e-12);
    EXPECT_NEAR((s.v_W_m_s - Vec3(0.5, -0.25, 0.1)).norm(), 0.0, 1e-12);
    // w_W = (0.5, 0, 0) seen from a body yawed by ψ: R_z(ψ)ᵀ w_W = 0.5 (cos ψ, −sin ψ, 0).
    EXPECT_NEAR((s.w_B_rad_s - Vec3(0.5 * std::cos(psi), -0.5 * std::sin(psi), 0.0)).norm(), 0.0, 1e-12);
  }
  // A converted message assigns: the checks include assign()'s.
  auto traj = std::make_unique<SampledTrajectory>();
  EXPECT_TRUE(traj->assign(r.out.data(), r.c.n, r.c.columns).ok());
  EXPECT_NEAR((traj->evaluate(0.7).p_W_m - r.out[7].p_W_m).norm(), 0.0, 1e-9);
}

TEST(TrajectoryConversion, AccelerationsAreTheLinearPartAndAColumnOfItsOwn) {
  auto specs = line_specs(6, false);
  for (auto& s : specs) {
    s.has_acceleration = true;
    s.a_W = Vec3(0.0, 0.0, -0.5);
  }
  const Converted r = convert(specs);
  ASSERT_TRUE(r.c.ok()) << describe(r.c, kTopic);
  EXPECT_FALSE(r.c.columns.velocity);
  EXPECT_TRUE(r.c.columns.acceleration);
  EXPECT_EQ(r.out[3].a_W_m_s2, Vec3(0.0, 0.0, -0.5));
  EXPECT_EQ(r.out[3].v_W_m_s, Vec3::Zero());
}

TEST(TrajectoryConversion, NearlyUnitQuaternionsAreNormalised) {
  auto specs = line_specs(6, false);
  specs[2].q.coeffs() *= 1.0005;
  const Converted r = convert(specs);
  ASSERT_TRUE(r.c.ok());
  EXPECT_NEAR(r.out[2].q_WB.norm(), 1.0, 1e-15);
}

void expect_refusal(const std::vector<TrajPointSpec>& specs, TrajectoryMsgError e, std::size_t index,
                    const std::string& text, std::size_t capacity = 0) {
  const Converted r = convert(specs, capacity);
  EXPECT_EQ(r.c.error, e) << describe(r.c, kTopic);
  EXPECT_EQ(r.c.index, index);
  EXPECT_EQ(r.c.n, 0u);
  EXPECT_EQ(describe(r.c, kTopic), text);
}

TEST(TrajectoryConversion, TooFewPoints) {
  expect_refusal(line_specs(4, false), TrajectoryMsgError::kTooFewPoints, 4,
                 "rt/omav/command/trajectory: 4 points: too few points (expected 5..8192)");
}

TEST(TrajectoryConversion, MoreThanTheCapacityIsRefused) {
  const std::size_t n = SampledTrajectory::kCapacity + 1;
  expect_refusal(line_specs(n, false), TrajectoryMsgError::kTooManyPoints, n,
                 "rt/omav/command/trajectory: 8193 points: too many points (expected 5..8192)");
  // Exactly the capacity converts.
  EXPECT_TRUE(convert(line_specs(SampledTrajectory::kCapacity, false)).c.ok());
  // A smaller buffer of the caller's bounds it too.
  expect_refusal(line_specs(10, false), TrajectoryMsgError::kTooManyPoints, 10,
                 "rt/omav/command/trajectory: 10 points: too many points (expected 5..8192)", 9);
}

TEST(TrajectoryConversion, NonMonotonicTimes) {
  auto specs = line_specs(10, false);
  specs[6].t_s = specs[5].t_s;  // equal is not increasing
  expect_refusal(specs, TrajectoryMsgError::kTimeNotIncreasing, 6,
                 "rt/omav/command/trajectory: point 6: time not increasing");
  specs = line_specs(10, false);
  specs[3].t_s = 0.15;  // before point 2 (0.2 s)
  specs[3].p_W = specs[2].p_W;
  expect_refusal(specs, TrajectoryMsgError::kTimeNotIncreasing, 3,
                 "rt/omav/command/trajectory: point 3: time not increasing");
}

TEST(TrajectoryConversion, NonFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto specs = line_specs(10, true);
  specs[4].p_W.y() = nan;
  expect_refusal(specs, TrajectoryMsgError::kNonFinite, 4,
                 "rt/omav/command/trajectory: point 4: non-finite value");
  specs = line_specs(10, true);
  specs[7].q.x() = inf;
  expect_refusal(specs, TrajectoryMsgError::kNonFinite, 7,
                 "rt/omav/command/trajectory: point 7: non-finite value");
  specs = line_specs(10, true);
  specs[2].w_W.z() = nan;
  expect_refusal(specs, TrajectoryMsgError::kNonFinite, 2,
                 "rt/omav/command/trajectory: point 2: non-finite value");
  specs = line_specs(10, false);
  for (auto& s : specs) s.has_acceleration = true;
  specs[9].a_W.x() = -inf;
  expect_refusal(specs, TrajectoryMsgError::kNonFinite, 9,
                 "rt/omav/command/trajectory: point 9: non-finite value");
}

TEST(TrajectoryConversion, NonUnitQuaternions) {
  auto specs = line_specs(10, false);
  specs[5].q.coeffs() *= 1.01;
  expect_refusal(specs, TrajectoryMsgError::kQuaternionNotUnit, 5,
                 "rt/omav/command/trajectory: point 5: quaternion not unit");
  specs = line_specs(10, false);
  specs[0].q.coeffs().setZero();
  expect_refusal(specs, TrajectoryMsgError::kQuaternionNotUnit, 0,
                 "rt/omav/command/trajectory: point 0: quaternion not unit");
}

TEST(TrajectoryConversion, RotationStepBeyondTheStencilLimit) {
  auto specs = line_specs(10, false);
  for (std::size_t i = 5; i < 10; ++i)
    specs[i].q = Quat(Eigen::AngleAxisd(0.05 * static_cast<double>(i) + 0.7, Vec3::UnitZ()));
  expect_refusal(specs, TrajectoryMsgError::kRotationStepTooLarge, 5,
                 "rt/omav/command/trajectory: point 5: rotation step too large");
}

TEST(TrajectoryConversion, PointWithoutTransform) {
  auto specs = line_specs(10, false);
  specs[8].has_transform = false;
  expect_refusal(specs, TrajectoryMsgError::kNoTransform, 8,
                 "rt/omav/command/trajectory: point 8: no transform (transforms[] is empty)");
}

TEST(TrajectoryConversion, VelocitiesForSomePointsOnly) {
  auto specs = line_specs(10, true);
  specs[4].has_velocity = false;
  expect_refusal(specs, TrajectoryMsgError::kColumnsInconsistent, 4,
                 "rt/omav/command/trajectory: point 4: velocities or accelerations given for some points only");
}

TEST(TrajectoryConversion, UnnormalisedDuration) {
  auto specs = line_specs(10, false);
  specs[3].nanosec_override = 1000000000u;
  expect_refusal(specs, TrajectoryMsgError::kBadTime, 3,
                 "rt/omav/command/trajectory: point 3: time field with nanosec >= 1e9");
}

}  // namespace
}  // namespace omav::dds
