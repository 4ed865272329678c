// Round trips through real Cyclone DDS on loopback (config/cyclonedds-loopback.xml), a writer
// and a reader on two participants of this process: odometry -> StateMeasurement, trajectory
// -> TrajectorySample points (and refusals after the trip), ROS 2 topic and type names, the
// QoS of every endpoint, and the bytes on the wire (plain CDR, as rmw_cyclonedds_cpp sends).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>
#include <geometry_msgs/msg/PoseStamped.h>

#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#include "drivers/dds/trajectory_conversion.hpp"
#include "tests/drivers/dds/dds_test_env.hpp"
#include "tests/drivers/dds/msg_builders.hpp"

namespace omav::dds {
namespace {

constexpr std::int64_t kSecond_ns = 1000000000;

class DdsRoundTrip : public ::testing::Test {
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
  // Writes until the reader holds data (best effort may drop the first samples before the
  // match is complete), at most 5 s.
  static bool write_until_received(Writer& w, Reader& r, const void* sample) {
    for (int i = 0; i < 100; ++i) {
      if (!w.write(sample)) return false;
      if (r.wait(50'000'000)) return true;
    }
    return false;
  }
  static bool wait_matched(const Writer& w, const Reader& r) {
    for (int i = 0; i < 500 && (w.matched() == 0 || r.matched() == 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return w.matched() > 0 && r.matched() > 0;
  }
  DdsParams params_;
  std::unique_ptr<Participant> pub_, sub_;
};

TEST_F(DdsRoundTrip, OdometryArrivesAsTheHandDerivedStateMeasurement) {
  Writer w(*pub_, kOdometryTopic);
  Reader r(*sub_, kOdometryTopic);
  ASSERT_TRUE(wait_matched(w, r));

  // Yawed by 90° (body x = world y), rolling 0.1 rad/s about body x, moving 1 m/s along body
  // x and 2 m/s along body y, 3 m/s up; REP 105: the twist is in the child (body) frame.
  const double h = std::sqrt(0.5);
  nav_msgs_msg_dds__Odometry_ m{};
  char world[] = "world", body[] = "base_link";
  m.header.frame_id = world;
  m.child_frame_id = body;
  m.header.stamp.sec = 1700000000;
  m.header.stamp.nanosec = 250000000u;
  m.pose.pose.position = {1.0, -2.0, 0.5};
  m.pose.pose.orientation = {0.0, 0.0, h, h};  // x y z w
  m.twist.twist.linear = {1.0, 2.0, 3.0};
  m.twist.twist.angular = {0.1, 0.0, 0.0};
  ASSERT_TRUE(write_until_received(w, r, &m));

  int got = 0;
  OdometrySample s;
  OdometryError err = OdometryError::kNonFinite;
  r.take<nav_msgs_msg_dds__Odometry_>([&](const nav_msgs_msg_dds__Odometry_& in, const dds_sample_info_t&) {
    ++got;
    EXPECT_STREQ(in.child_frame_id, "base_link");
    EXPECT_STREQ(in.header.frame_id, "world");
    err = odometry_to_sample(in, OdometryParams{}, s);
  });
  ASSERT_GE(got, 1);
  ASSERT_EQ(err, OdometryError::kNone);
  EXPECT_EQ(s.sender_stamp_ns, 1700000000 * kSecond_ns + 250000000);
  EXPECT_TRUE(s.m.valid);
  EXPECT_EQ(s.m.x.p_W_m, Vec3(1.0, -2.0, 0.5));
  EXPECT_NEAR(s.m.x.q_WB.angularDistance(Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()))), 0.0, 1e-15);
  EXPECT_NEAR((s.m.x.v_B_m_s - Vec3(1.0, 2.0, 3.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.m.x.w_B_rad_s - Vec3(0.1, 0.0, 0.0)).norm(), 0.0, 1e-15);
  // R_z(90°)(1, 2, 3) = (−2, 1, 3): the world velocity omav's model derives from v_B.
  EXPECT_NEAR((s.m.x.v_W_m_s() - Vec3(-2.0, 1.0, 3.0)).norm(), 0.0, 1e-15);
}

// Sends the message and returns the conversion of what arrived.
TrajectoryConversion trip(Writer& w, Reader& r, trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& msg,
                          std::vector<TrajectorySample>& out) {
  TrajectoryConversion c;
  c.error = TrajectoryMsgError::kBadTime;
  int got = 0;
  EXPECT_TRUE(w.write(&msg));  // reliable: one write is enough
  for (int i = 0; i < 100 && got == 0; ++i) {
    r.wait(50'000'000);
    r.take<trajectory_msgs_msg_dds__MultiDOFJointTrajectory_>(
        [&](const trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& in, const dds_sample_info_t&) {
          ++got;
          c = trajectory_from_msg(in, out.data(), out.size());
        });
  }
  EXPECT_EQ(got, 1);
  return c;
}

TEST_F(DdsRoundTrip, MultiDofTrajectoryArrivesAsTrajectorySamples) {
  Writer w(*pub_, kTrajectoryTopic);
  Reader r(*sub_, kTrajectoryTopic);
  ASSERT_TRUE(wait_matched(w, r));
  std::vector<TrajectorySample> out(SampledTrajectory::kCapacity);

  const std::size_t n = 50;
  auto specs = test::line_specs(n, true);
  for (auto& sp : specs) {
    sp.has_acceleration = true;
    sp.a_W = Vec3(0.0, 0.1, 0.0);
  }
  test::TrajectoryMsgBuilder b(specs);
  b.msg().header.stamp.sec = 42;
  const TrajectoryConversion c = trip(w, r, b.msg(), out);
  ASSERT_TRUE(c.ok()) << describe(c, pub_->dds_topic_name(kTrajectoryTopic));
  EXPECT_EQ(c.n, n);
  EXPECT_EQ(c.header_stamp_ns, 42 * kSecond_ns);
  EXPECT_TRUE(c.columns.velocity && c.columns.body_rate && c.columns.acceleration);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i), psi = 0.05 * static_cast<double>(i);
    EXPECT_NEAR(out[i].t_s, t, 1e-9);
    EXPECT_NEAR((out[i].p_W_m - Vec3(0.5 * t, -0.25 * t, 1.0 + 0.1 * t)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(out[i].q_WB.angularDistance(Quat(Eigen::AngleAxisd(psi, Vec3::UnitZ()))), 0.0, 1e-12);
    EXPECT_NEAR((out[i].w_B_rad_s - Vec3(0.5 * std::cos(psi), -0.5 * std::sin(psi), 0.0)).norm(), 0.0, 1e-12);
    EXPECT_EQ(out[i].a_W_m_s2, Vec3(0.0, 0.1, 0.0));
  }
  auto traj = std::make_unique<SampledTrajectory>();
  EXPECT_TRUE(traj->assign(out.data(), c.n, c.columns).ok());
}

TEST_F(DdsRoundTrip, InvalidTrajectoriesAreRefusedByNameAfterTheTrip) {
  Writer w(*pub_, kTrajectoryTopic);
  Reader r(*sub_, kTrajectoryTopic);
  ASSERT_TRUE(wait_matched(w, r));
  std::vector<TrajectorySample> out(SampledTrajectory::kCapacity);
  const std::string topic = sub_->dds_topic_name(kTrajectoryTopic);

  {  // one point over the capacity: 8193 points, about 1.3 MB on the wire
    test::TrajectoryMsgBuilder b(test::line_specs(SampledTrajectory::kCapacity + 1, false));
    const TrajectoryConversion c = trip(w, r, b.msg(), out);
    EXPECT_EQ(c.error, TrajectoryMsgError::kTooManyPoints);
    EXPECT_EQ(describe(c, topic),
              "rt/omav/command/trajectory: 8193 points: too many points (expected 5..8192)");
  }
  {
    auto specs = test::line_specs(12, false);
    specs[9].t_s = specs[8].t_s - 0.05;
    test::TrajectoryMsgBuilder b(specs);
    const TrajectoryConversion c = trip(w, r, b.msg(), out);
    EXPECT_EQ(c.error, TrajectoryMsgError::kTimeNotIncreasing);
    EXPECT_EQ(describe(c, topic), "rt/omav/command/trajectory: point 9: time not increasing");
  }
  {
    auto specs = test::line_specs(12, false);
    specs[2].p_W.z() = std::nan("");
    test::TrajectoryMsgBuilder b(specs);
    EXPECT_EQ(trip(w, r, b.msg(), out).error, TrajectoryMsgError::kNonFinite);
  }
  {
    auto specs = test::line_specs(12, false);
    specs[11].q.coeffs() *= 0.9;
    test::TrajectoryMsgBuilder b(specs);
    EXPECT_EQ(trip(w, r, b.msg(), out).error, TrajectoryMsgError::kQuaternionNotUnit);
  }
}

// ROS 2's names, written out here by hand from rosidl's rule <pkg>::msg::dds_::<Name>_ and
// rmw_cyclonedds_cpp's "rt" + fully qualified topic name.
const std::map<std::string, std::pair<std::string, std::string>>& expected_names() {
  static const std::map<std::string, std::pair<std::string, std::string>> m = {
      {"odometry", {"rt/omav/odometry", "nav_msgs::msg::dds_::Odometry_"}},
      {"command/trajectory",
       {"rt/omav/command/trajectory", "trajectory_msgs::msg::dds_::MultiDOFJointTrajectory_"}},
      {"command/pose", {"rt/omav/command/pose", "geometry_msgs::msg::dds_::PoseStamped_"}},
      {"command/operator", {"rt/omav/command/operator", "std_msgs::msg::dds_::String_"}},
      {"command/reply", {"rt/omav/command/reply", "std_msgs::msg::dds_::String_"}},
      {"status", {"rt/omav/status", "diagnostic_msgs::msg::dds_::DiagnosticStatus_"}},
      {"predicted_path", {"rt/omav/predicted_path", "nav_msgs::msg::dds_::Path_"}},
      {"reference", {"rt/omav/reference", "geometry_msgs::msg::dds_::PoseStamped_"}},
      {"wrench", {"rt/omav/wrench", "geometry_msgs::msg::dds_::WrenchStamped_"}},
      {"disturbance", {"rt/omav/disturbance", "geometry_msgs::msg::dds_::WrenchStamped_"}},
      {"actuators", {"rt/omav/actuators", "sensor_msgs::msg::dds_::JointState_"}},
  };
  return m;
}

// The documented QoS (docs/ros2-wire.md): true = reliable depth 10, false = best effort depth 5.
const std::map<std::string, bool>& expected_reliable() {
  static const std::map<std::string, bool> m = {
      {"odometry", false},      {"command/trajectory", true}, {"command/pose", true},
      {"command/operator", true}, {"command/reply", true},    {"status", true},
      {"predicted_path", true}, {"reference", false},         {"wrench", false},
      {"disturbance", false},   {"actuators", false}};
  return m;
}

void expect_qos(const dds_qos_t* q, const std::string& name) {
  const bool reliable = expected_reliable().at(name);
  dds_reliability_kind_t rk{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(q, &rk, &blocking)) << name;
  EXPECT_EQ(rk, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT) << name;
  dds_history_kind_t hk{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q, &hk, &depth)) << name;
  EXPECT_EQ(hk, DDS_HISTORY_KEEP_LAST) << name;
  EXPECT_EQ(depth, reliable ? 10 : 5) << name;
  dds_durability_kind_t dk{};
  ASSERT_TRUE(dds_qget_durability(q, &dk)) << name;
  EXPECT_EQ(dk, DDS_DURABILITY_VOLATILE) << name;
  uint32_t nrep = 0;
  dds_data_representation_id_t* reps = nullptr;
  ASSERT_TRUE(dds_qget_data_representation(q, &nrep, &reps)) << name;
  ASSERT_EQ(nrep, 1u) << name;
  EXPECT_EQ(reps[0], DDS_DATA_REPRESENTATION_XCDR1) << name;
  dds_free(reps);
}

TEST_F(DdsRoundTrip, EveryEndpointHasRos2TopicAndTypeNamesAndTheDocumentedQos) {
  ASSERT_EQ(expected_names().size(), kTopicCount);
  for (const TopicSpec* t : kAllTopics) {
    const auto& [topic_name, type_name] = expected_names().at(t->name);
    dds_entity_t endpoint = 0, topic = 0;
    std::unique_ptr<Writer> w;
    std::unique_ptr<Reader> r;
    if (t->direction == Direction::kOut) {
      w = std::make_unique<Writer>(*pub_, *t);
      endpoint = w->handle();
      topic = w->topic();
    } else {
      r = std::make_unique<Reader>(*sub_, *t);
      endpoint = r->handle();
      topic = r->topic();
    }
    char buf[256];
    ASSERT_EQ(dds_get_name(topic, buf, sizeof buf), static_cast<dds_return_t>(topic_name.size()));
    EXPECT_EQ(std::string(buf), topic_name);
    ASSERT_GT(dds_get_type_name(topic, buf, sizeof buf), 0);
    EXPECT_EQ(std::string(buf), type_name);
    dds_qos_t* q = dds_create_qos();
    ASSERT_EQ(dds_get_qos(endpoint, q), DDS_RETCODE_OK);
    expect_qos(q, t->name);
    dds_delete_qos(q);
  }
}

TEST_F(DdsRoundTrip, BytesOnTheWireArePlainLittleEndianCdr) {
  Writer w(*pub_, kReferenceTopic);
  Reader r(*sub_, kReferenceTopic);
  ASSERT_TRUE(wait_matched(w, r));
  geometry_msgs_msg_dds__PoseStamped_ m{};
  char frame[] = "w";
  m.header.stamp.sec = 3;
  m.header.stamp.nanosec = 7u;
  m.header.frame_id = frame;
  m.pose.position = {1.0, 2.0, 3.0};
  m.pose.orientation = {0.0, 0.0, 0.0, 1.0};
  ASSERT_TRUE(write_until_received(w, r, &m));

  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  ASSERT_EQ(dds_takecdr(r.handle(), &sd, 1, &info, DDS_ANY_STATE), 1);
  const uint32_t size = ddsi_serdata_size(sd);
  std::vector<unsigned char> bytes(size);
  ddsi_serdata_to_ser(sd, 0, size, bytes.data());
  ddsi_serdata_unref(sd);

  // Hand-built CDR of geometry_msgs/PoseStamped: encapsulation CDR_LE (00 01 00 00), then
  // int32 sec, uint32 nanosec, string (uint32 length incl. NUL, chars), padding to 8 for the
  // doubles (alignment counted from after the 4-byte encapsulation header), 7 doubles.
  std::vector<unsigned char> expect = {0x00, 0x01, 0x00, 0x00, 3, 0, 0, 0, 7, 0, 0, 0, 2, 0, 0, 0, 'w', 0};
  while ((expect.size() - 4) % 8 != 0) expect.push_back(0);
  for (const double d : {1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0}) {
    unsigned char b[8];
    std::memcpy(b, &d, 8);
    expect.insert(expect.end(), b, b + 8);
  }
  ASSERT_GE(bytes.size(), expect.size());
  // Cyclone may pad the payload to a multiple of 4 (and says so in the options' low bits).
  EXPECT_EQ(std::vector<unsigned char>(bytes.begin(), bytes.begin() + static_cast<long>(expect.size())), expect);
  EXPECT_LE(bytes.size() - expect.size(), 3u);
}

}  // namespace
}  // namespace omav::dds
