// omav hears what a ROS 2 node sends: samples built byte by byte here, in plain CDR (XCDR1
// little endian) from the ROS 2 message definitions' field order — as rmw_cyclonedds_cpp
// serializes them, independently of omav's IDL — are written raw (dds_writecdr), received
// as omav's types and converted.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>

#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#include "drivers/dds/trajectory_conversion.hpp"
#include "tests/drivers/dds/dds_test_env.hpp"

namespace omav::dds {
namespace {

// XCDR1 little endian: a 4-byte encapsulation header (00 01 00 00), then each primitive
// aligned to its size counted from the end of the header; strings as uint32 length (with the
// NUL) and bytes; sequences as uint32 count and elements.
class Cdr {
 public:
  Cdr() : b_{0x00, 0x01, 0x00, 0x00} {}
  Cdr& i32(std::int32_t v) { return raw(&v, 4); }
  Cdr& u32(std::uint32_t v) { return raw(&v, 4); }
  Cdr& f64(double v) { return raw(&v, 8); }
  Cdr& str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
    return *this;
  }
  std::vector<unsigned char>& bytes() {
    while ((b_.size() - 4) % 4 != 0) b_.push_back(0);  // padded to 4, as Cyclone expects
    return b_;
  }

 private:
  Cdr& raw(const void* v, std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
    const auto* p = static_cast<const unsigned char*>(v);
    b_.insert(b_.end(), p, p + n);
    return *this;
  }
  std::vector<unsigned char> b_;
};

class Ros2Bytes : public ::testing::Test {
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
  // Writes `bytes` raw on spec's topic (the sertype is taken from a sample of a typed write,
  // read back serialized) and calls check(const T&) on what the typed reader receives.
  template <class T, class F>
  void send_raw(const TopicSpec& spec, const T& typed_probe, std::vector<unsigned char>& bytes, F&& check) {
    Writer w(*pub_, spec);
    Reader probe(*sub_, spec);
    for (int i = 0; i < 500 && (w.matched() == 0 || probe.matched() == 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    for (int i = 0; i < 100 && sd == nullptr; ++i) {
      ASSERT_TRUE(w.write(&typed_probe));
      probe.wait(50'000'000);
      if (dds_takecdr(probe.handle(), &sd, 1, &info, DDS_ANY_STATE) != 1) sd = nullptr;
    }
    ASSERT_NE(sd, nullptr);
    ddsrt_iovec_t iov;
    iov.iov_base = bytes.data();
    iov.iov_len = bytes.size();
    int got = 0;
    for (int i = 0; i < 100 && got == 0; ++i) {
      ddsi_serdata* raw = ddsi_serdata_from_ser_iov(sd->type, SDK_DATA, 1, &iov, bytes.size());
      ASSERT_NE(raw, nullptr) << "Cyclone refused the bytes";
      ASSERT_EQ(dds_writecdr(w.handle(), raw), DDS_RETCODE_OK);  // takes the reference
      probe.wait(50'000'000);
      probe.take<T>([&](const T& in, const dds_sample_info_t&) {
        if (got++ == 0) check(in);
      });
    }
    ddsi_serdata_unref(sd);
    EXPECT_GT(got, 0);
  }
  DdsParams params_;
  std::unique_ptr<Participant> pub_, sub_;
};

TEST_F(Ros2Bytes, OdometryFromRos2BytesConverts) {
  // nav_msgs/Odometry: Header (Time stamp {int32 sec, uint32 nanosec}, string frame_id),
  // string child_frame_id, PoseWithCovariance (Pose {Point x y z, Quaternion x y z w},
  // float64[36]), TwistWithCovariance (Twist {Vector3 linear, Vector3 angular}, float64[36]).
  Cdr c;
  c.i32(1700000123).u32(456u).str("odom").str("base_link");
  c.f64(1.5).f64(-2.5).f64(3.5);         // position
  c.f64(0.0).f64(0.0).f64(1.0).f64(0.0);  // orientation x y z w: 180° about z
  for (int i = 0; i < 36; ++i) c.f64(i == 0 ? 0.01 : 0.0);
  c.f64(0.25).f64(0.5).f64(-0.75);        // linear (body)
  c.f64(0.0).f64(0.0).f64(0.125);         // angular (body)
  for (int i = 0; i < 36; ++i) c.f64(0.0);

  nav_msgs_msg_dds__Odometry_ probe{};
  char empty[] = "";
  probe.header.frame_id = empty;
  probe.child_frame_id = empty;
  probe.pose.pose.orientation.w = 1.0;
  send_raw(kOdometryTopic, probe, c.bytes(), [](const nav_msgs_msg_dds__Odometry_& m) {
    EXPECT_STREQ(m.header.frame_id, "odom");
    EXPECT_STREQ(m.child_frame_id, "base_link");
    EXPECT_EQ(m.pose.covariance[0], 0.01);
    OdometrySample s;
    ASSERT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNone);
    EXPECT_EQ(s.sender_stamp_ns, 1700000123LL * 1000000000LL + 456);
    EXPECT_EQ(s.m.x.p_W_m, Vec3(1.5, -2.5, 3.5));
    EXPECT_NEAR(s.m.x.q_WB.angularDistance(Quat(0.0, 0.0, 0.0, 1.0)), 0.0, 1e-15);
    EXPECT_EQ(s.m.x.v_B_m_s, Vec3(0.25, 0.5, -0.75));
    EXPECT_EQ(s.m.x.w_B_rad_s, Vec3(0.0, 0.0, 0.125));
    // Turned around (180° about z): forward 0.25 in the body is −0.25 in the world.
    EXPECT_NEAR((s.m.x.v_W_m_s() - Vec3(-0.25, -0.5, -0.75)).norm(), 0.0, 1e-15);
  });
}

TEST_F(Ros2Bytes, MultiDofTrajectoryFromRos2BytesConverts) {
  // trajectory_msgs/MultiDOFJointTrajectory: Header, string[] joint_names, points[]: each
  // Transform[] transforms {Vector3 translation, Quaternion rotation}, Twist[] velocities,
  // Twist[] accelerations, Duration time_from_start {int32 sec, uint32 nanosec}.
  Cdr c;
  c.i32(0).u32(0).str("world");
  c.u32(1).str("base_link");
  const std::uint32_t n = 6;
  c.u32(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    c.u32(1).f64(0.2 * i).f64(0.0).f64(1.0).f64(0.0).f64(0.0).f64(0.0).f64(1.0);
    c.u32(1).f64(0.2).f64(0.0).f64(0.0).f64(0.0).f64(0.0).f64(0.0);  // one velocity
    c.u32(0);                                                        // no acceleration
    c.i32(static_cast<std::int32_t>(i / 2)).u32((i % 2) * 500000000u);  // 0, 0.5, 1, ... s
  }
  trajectory_msgs_msg_dds__MultiDOFJointTrajectory_ probe{};
  char world[] = "world";
  probe.header.frame_id = world;
  send_raw(kTrajectoryTopic, probe, c.bytes(), [&](const trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& m) {
    ASSERT_EQ(m.joint_names._length, 1u);
    EXPECT_STREQ(m.joint_names._buffer[0], "base_link");
    std::vector<TrajectorySample> out(16);
    const TrajectoryConversion conv = trajectory_from_msg(m, out.data(), out.size());
    ASSERT_TRUE(conv.ok()) << describe(conv, "rt/omav/command/trajectory");
    ASSERT_EQ(conv.n, n);
    EXPECT_TRUE(conv.columns.velocity);
    EXPECT_FALSE(conv.columns.acceleration);
    for (std::uint32_t i = 0; i < n; ++i) {
      EXPECT_NEAR(out[i].t_s, 0.5 * i, 1e-12);
      EXPECT_NEAR(out[i].p_W_m.x(), 0.2 * i, 1e-15);
      EXPECT_EQ(out[i].p_W_m.z(), 1.0);
      EXPECT_EQ(out[i].v_W_m_s, Vec3(0.2, 0.0, 0.0));
    }
  });
}

}  // namespace
}  // namespace omav::dds
