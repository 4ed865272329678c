// The output messages (drivers/dds/output_messages.hpp) and the command inputs
// (input_messages.hpp) through real DDS on loopback, with hand-derived contents; and the
// conversions' promise of no heap allocation (the process's heap hook counts).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/dds/input_messages.hpp"
#include "drivers/dds/output_messages.hpp"
#include "drivers/dds/participant.hpp"
#include "drivers/dds/trajectory_conversion.hpp"
#include "tests/drivers/dds/dds_test_env.hpp"
#include "tests/drivers/dds/msg_builders.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::dds {
namespace {

class DdsMessages : public ::testing::Test {
 protected:
  void SetUp() override {
    params_ = test::loopback_params();
    pub_ = std::make_unique<Participant>(params_);
    sub_ = std::make_unique<Participant>(params_);
  }
  void TearDown() override {
    sub_.reset();
    pub_.reset();
  }
  // Publishes msg on spec until one arrives; calls check(const T&) on it.
  template <class T, class F>
  void trip(const TopicSpec& spec, const T& msg, F&& check) {
    Writer w(*pub_, spec);
    Reader r(*sub_, spec);
    for (int i = 0; i < 500 && (w.matched() == 0 || r.matched() == 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    int got = 0;
    for (int i = 0; i < 100 && got == 0; ++i) {
      ASSERT_TRUE(w.write(&msg));
      r.wait(50'000'000);
      r.take<T>([&](const T& in, const dds_sample_info_t&) {
        if (got++ == 0) check(in);
      });
    }
    EXPECT_GT(got, 0) << spec.name;
  }
  DdsParams params_;
  std::unique_ptr<Participant> pub_, sub_;
};

TEST_F(DdsMessages, ActuatorsAreTiltPositionsAndRotorVelocitiesByName) {
  hal::ActuatorCommand cmd;
  cmd.stamp_ns = 5'000'000'001;
  cmd.n_units = 2;
  cmd.n_rotors = 3;
  cmd.tilt_rad[0] = 0.1;
  cmd.tilt_rad[1] = -0.2;
  cmd.rotor_speed_rad_s[0] = 100.0;
  cmd.rotor_speed_rad_s[1] = 200.0;
  cmd.rotor_speed_rad_s[2] = 300.0;
  auto js = std::make_unique<JointStateMsg>();
  js->fill(cmd);
  trip(kActuatorsTopic, js->msg(), [](const sensor_msgs_msg_dds__JointState_& m) {
    EXPECT_EQ(m.header.stamp.sec, 5);
    EXPECT_EQ(m.header.stamp.nanosec, 1u);
    ASSERT_EQ(m.name._length, 5u);
    ASSERT_EQ(m.position._length, 5u);
    ASSERT_EQ(m.velocity._length, 5u);
    EXPECT_EQ(m.effort._length, 0u);
    const char* names[] = {"tilt_0", "tilt_1", "rotor_0", "rotor_1", "rotor_2"};
    const double pos[] = {0.1, -0.2, 0, 0, 0}, vel[] = {0, 0, 100, 200, 300};
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_STREQ(m.name._buffer[i], names[i]);
      EXPECT_EQ(m.position._buffer[i], pos[i]);
      EXPECT_EQ(m.velocity._buffer[i], vel[i]);
    }
  });
}

TEST_F(DdsMessages, DisturbanceForceIsPublishedInTheBodyFrame) {
  // Yawed 90°: a world +x force is a body −y force (R_z(90°)ᵀ (1, 0, 0) = (0, −1, 0)).
  Disturbance d;
  d.df_W_N = Vec3(1.0, 0.0, 0.0);
  d.dtau_B_Nm = Vec3(0.0, 0.0, 0.3);
  WrenchStampedMsg w;
  w.fill_disturbance(0, d, Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ())));
  trip(kDisturbanceTopic, w.msg(), [](const geometry_msgs_msg_dds__WrenchStamped_& m) {
    EXPECT_STREQ(m.header.frame_id, "base_link");
    EXPECT_NEAR(m.wrench.force.x, 0.0, 1e-15);
    EXPECT_NEAR(m.wrench.force.y, -1.0, 1e-15);
    EXPECT_NEAR(m.wrench.force.z, 0.0, 1e-15);
    EXPECT_EQ(m.wrench.torque.z, 0.3);
  });
}

TEST_F(DdsMessages, PredictedPathCarriesEveryHorizonPose) {
  const std::size_t n = 21;  // horizon_steps 20 + 1
  std::vector<std::int64_t> t(n);
  std::vector<RigidBodyState> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = 1'000'000'000 + static_cast<std::int64_t>(i) * 50'000'000;  // 50 ms steps
    x[i].p_W_m = Vec3(0.1 * static_cast<double>(i), 0.0, 1.0);
    x[i].q_WB = Quat(Eigen::AngleAxisd(0.01 * static_cast<double>(i), Vec3::UnitZ()));
  }
  auto path = std::make_unique<PathMsg>();
  ASSERT_TRUE(path->fill(t.data(), x.data(), n));
  EXPECT_FALSE(path->fill(t.data(), x.data(), PathMsg::kMaxPoses + 1));
  trip(kPredictedPathTopic, path->msg(), [&](const nav_msgs_msg_dds__Path_& m) {
    EXPECT_STREQ(m.header.frame_id, "world");
    ASSERT_EQ(m.poses._length, n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& p = m.poses._buffer[i];
      EXPECT_EQ(p.header.stamp.sec, 1 + static_cast<int>(i / 20));
      EXPECT_EQ(p.header.stamp.nanosec, static_cast<std::uint32_t>((i % 20) * 50'000'000));
      EXPECT_EQ(p.pose.position.x, 0.1 * static_cast<double>(i));
      EXPECT_NEAR(p.pose.orientation.z, std::sin(0.005 * static_cast<double>(i)), 1e-15);
    }
  });
}

TEST_F(DdsMessages, StatusIsADiagnosticStatusWithKeyValues) {
  StatusMsg s;
  s.reset(StatusMsg::kWarn, "hover");
  ASSERT_TRUE(s.add("mode", "hover"));
  ASSERT_TRUE(s.add("controller", "nmpc"));
  ASSERT_TRUE(s.add("odometry_stale", std::int64_t{3}));
  ASSERT_TRUE(s.add("x0_age_ms", 1.25));
  for (std::size_t i = 4; i < StatusMsg::kMaxValues; ++i) ASSERT_TRUE(s.add("k", "v"));
  EXPECT_FALSE(s.add("one_too_many", "v"));
  trip(kStatusTopic, s.msg(), [](const diagnostic_msgs_msg_dds__DiagnosticStatus_& m) {
    EXPECT_EQ(m.level, 1);
    EXPECT_STREQ(m.name, "omav");
    EXPECT_STREQ(m.hardware_id, "omav_fc");
    EXPECT_STREQ(m.message, "hover");
    ASSERT_EQ(m.values._length, StatusMsg::kMaxValues);
    EXPECT_STREQ(m.values._buffer[0].key, "mode");
    EXPECT_STREQ(m.values._buffer[1].value, "nmpc");
    EXPECT_STREQ(m.values._buffer[2].value, "3");
    EXPECT_STREQ(m.values._buffer[3].value, "1.25");
  });
}

TEST_F(DdsMessages, OperatorCommandAndReplyAreLinesOfText) {
  std_msgs_msg_dds__String_ in{};
  char line[] = "takeoff 1.5";
  in.data = line;
  trip(kOperatorCommandTopic, in, [](const std_msgs_msg_dds__String_& m) {
    CommandText c;
    ASSERT_EQ(command_text_from_msg(m, c), CommandTextError::kNone);
    EXPECT_STREQ(c.text.data(), "takeoff 1.5");
  });
  StringMsg reply;
  EXPECT_TRUE(reply.set("refused takeoff: not armed"));
  trip(kCommandReplyTopic, reply.msg(), [](const std_msgs_msg_dds__String_& m) {
    EXPECT_STREQ(m.data, "refused takeoff: not armed");
  });
  const std::string long_line(kCommandTextBytes, 'a');
  std_msgs_msg_dds__String_ too_long{const_cast<char*>(long_line.c_str())};
  CommandText c;
  EXPECT_EQ(command_text_from_msg(too_long, c), CommandTextError::kTooLong);
  EXPECT_EQ(c.text[0], '\0');
}

TEST_F(DdsMessages, PoseCommandIsAGoToPoseWithItsChecks) {
  PoseStampedMsg p;
  const Quat q(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  p.fill(7'000'000'000, Vec3(1.0, 2.0, 3.0), q);
  trip(kPoseCommandTopic, p.msg(), [&](const geometry_msgs_msg_dds__PoseStamped_& m) {
    PoseCommand c;
    ASSERT_EQ(pose_command_from_msg(m, 1e-3, c), OdometryError::kNone);
    EXPECT_EQ(c.sender_stamp_ns, 7'000'000'000);
    EXPECT_EQ(c.p_W_m, Vec3(1.0, 2.0, 3.0));
    EXPECT_NEAR(c.q_WB.angularDistance(q), 0.0, 1e-15);
  });
  geometry_msgs_msg_dds__PoseStamped_ bad = p.msg();
  bad.pose.orientation.w = 2.0;
  PoseCommand c;
  EXPECT_EQ(pose_command_from_msg(bad, 1e-3, c), OdometryError::kQuaternionNotUnit);
  bad = p.msg();
  bad.pose.position.x = std::nan("");
  EXPECT_EQ(pose_command_from_msg(bad, 1e-3, c), OdometryError::kNonFinite);
}

TEST(DdsConversionsHeap, FillsAndConversionsDoNotAllocate) {
  auto js = std::make_unique<JointStateMsg>();
  auto path = std::make_unique<PathMsg>();
  auto status = std::make_unique<StatusMsg>();
  std::vector<TrajectorySample> out(64);
  test::TrajectoryMsgBuilder b(test::line_specs(50, true));
  hal::ActuatorCommand cmd;
  cmd.n_units = 6;
  cmd.n_rotors = 12;
  std::vector<std::int64_t> t(21, 0);
  std::vector<RigidBodyState> x(21);
  nav_msgs_msg_dds__Odometry_ om;
  char w[] = "world", bl[] = "base_link";
  OdometrySample s;
  test::HeapGuard g;
  js->fill(cmd);
  path->fill(t.data(), x.data(), 21);
  status->reset(StatusMsg::kOk, "ok");
  status->add("a", 1.0);
  status->add("b", std::int64_t{2});
  const TrajectoryConversion c = trajectory_from_msg(b.msg(), out.data(), out.size());
  odometry_from_state(RigidBodyState{}, 0, w, bl, om);
  const OdometryError e = odometry_to_sample(om, OdometryParams{}, s);
  EXPECT_EQ(g.count(), 0u);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(e, OdometryError::kNone);
}

}  // namespace
}  // namespace omav::dds
