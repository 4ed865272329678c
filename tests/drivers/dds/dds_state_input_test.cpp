// DdsStateInput (drivers/dds/dds_state_input.hpp): odometry over DDS on loopback becomes
// hal::StateMeasurement on omav's time base; NaN, implausible, stale and future samples are
// counted and never reach read_latest(); read_latest() is heap-free.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include <time.h>

#include "drivers/dds/dds_state_input.hpp"
#include "tests/drivers/dds/dds_test_env.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::dds {
namespace {

constexpr std::int64_t kMs = 1'000'000, kS = 1'000'000'000;
constexpr std::int64_t kAhead = 1000 * kS;  // the publisher's clock reads 1000 s more

class DdsStateInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    params_ = test::loopback_params();
    pub_ = std::make_unique<Participant>(params_);
    sub_ = std::make_unique<Participant>(params_);
    in_ = std::make_unique<DdsStateInput>(*sub_, DdsStateParams{});
    w_ = std::make_unique<Writer>(*pub_, kOdometryTopic);
    for (int i = 0; i < 500 && (w_->matched() == 0 || in_->reader().matched() == 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GT(w_->matched(), 0u);
  }
  void TearDown() override {
    w_.reset();
    in_.reset();
    sub_.reset();
    pub_.reset();
  }
  // Publishes x stamped sender_ns and polls once it arrived, "now" being now_ns.
  int send(const RigidBodyState& x, std::int64_t sender_ns, std::int64_t now_ns,
           char* frame = nullptr, char* child = nullptr) {
    nav_msgs_msg_dds__Odometry_ m;
    odometry_from_state(x, sender_ns, frame != nullptr ? frame : world_, child != nullptr ? child : body_, m);
    EXPECT_TRUE(w_->write(&m));
    EXPECT_TRUE(in_->reader().wait(2 * kS));
    return in_->poll(now_ns);
  }
  static RigidBodyState state(double x_m) {
    RigidBodyState s;
    s.p_W_m = Vec3(x_m, 0.0, 1.0);
    s.q_WB = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
    s.v_B_m_s = Vec3(0.5, 0.0, 0.0);
    return s;
  }
  std::uint64_t count(const std::atomic<std::uint64_t>& a) const { return a.load(); }
  char world_[6] = "world", body_[10] = "base_link";
  DdsParams params_;
  std::unique_ptr<Participant> pub_, sub_;
  std::unique_ptr<DdsStateInput> in_;
  std::unique_ptr<Writer> w_;
};

TEST_F(DdsStateInputTest, SamplesArriveOnOmavTimeAndBadOnesAreCountedNotUsed) {
  hal::StateMeasurement out;
  EXPECT_FALSE(in_->read_latest(out));

  // Sent at local 1.000 s, received 1.002 s; then sent 1.010 s, received 1.011 s.
  EXPECT_EQ(send(state(1.0), kAhead + 1000 * kMs, 1002 * kMs), 1);
  EXPECT_EQ(send(state(2.0), kAhead + 1010 * kMs, 1011 * kMs), 1);
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.seq, 2u);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.x.p_W_m, Vec3(2.0, 0.0, 1.0));
  // Offset = the least delay's: 1.011 − 1001.010 s; the stamp maps to 1.011 s.
  EXPECT_EQ(in_->clock_map().offset_ns(), 1 * kMs - kAhead);
  EXPECT_EQ(out.stamp_ns, 1011 * kMs);

  RigidBodyState nan_state = state(3.0);
  nan_state.v_B_m_s.x() = std::nan("");
  EXPECT_EQ(send(nan_state, kAhead + 1020 * kMs, 1021 * kMs), 0);
  EXPECT_EQ(send(state(5000.0), kAhead + 1030 * kMs, 1031 * kMs), 0);  // 5 km away
  EXPECT_EQ(send(state(4.0), kAhead + 500 * kMs, 1041 * kMs), 0);      // stamped 0.5 s ago
  EXPECT_EQ(send(state(5.0), kAhead + 1550 * kMs, 1051 * kMs), 0);     // 0.5 s ahead

  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.seq, 2u);  // still the last good one
  EXPECT_EQ(out.x.p_W_m, Vec3(2.0, 0.0, 1.0));
  const DdsStateCounters& c = in_->counters();
  EXPECT_EQ(count(c.received), 6u);
  EXPECT_EQ(count(c.accepted), 2u);
  EXPECT_EQ(count(c.non_finite), 1u);
  EXPECT_EQ(count(c.implausible), 1u);
  EXPECT_EQ(count(c.stamp_too_old), 1u);
  EXPECT_EQ(count(c.stamp_future), 1u);
  EXPECT_EQ(in_->clock_map().resyncs(), 0u);

  // Genuine samples go on being accepted at the same offset.
  EXPECT_EQ(send(state(6.0), kAhead + 1060 * kMs, 1062 * kMs), 1);
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.seq, 3u);
  EXPECT_EQ(out.stamp_ns, 1061 * kMs);
}

TEST_F(DdsStateInputTest, SamplesInAnotherFrameAreRefused) {
  in_.reset();
  DdsStateParams p;
  p.frame_id = "world";
  p.child_frame_id = "base_link";
  in_ = std::make_unique<DdsStateInput>(*sub_, p);
  for (int i = 0; i < 500 && (w_->matched() == 0 || in_->reader().matched() == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  char world[] = "world", odom[] = "odom", base[] = "base_link", cam[] = "camera_link";
  EXPECT_EQ(send(state(1.0), kAhead + 1000 * kMs, 1001 * kMs, world, base), 1);
  EXPECT_EQ(send(state(2.0), kAhead + 1010 * kMs, 1011 * kMs, odom, base), 0);
  EXPECT_EQ(send(state(3.0), kAhead + 1020 * kMs, 1021 * kMs, world, cam), 0);
  EXPECT_EQ(in_->counters().wrong_frame.load(), 2u);
  EXPECT_EQ(in_->counters().accepted.load(), 1u);
  hal::StateMeasurement out;
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.x.p_W_m, Vec3(1.0, 0.0, 1.0));
}

TEST_F(DdsStateInputTest, ReadLatestIsHeapFree) {
  send(state(1.0), kAhead + 1000 * kMs, 1001 * kMs);
  hal::StateMeasurement out;
  test::HeapGuard g;
  bool ok = true;
  for (int i = 0; i < 1000; ++i) ok = in_->read_latest(out) && ok;
  EXPECT_EQ(g.count(), 0u);
  EXPECT_TRUE(ok);
}

TEST(LatestSlot, TheConsumerAlwaysGetsAWholeNewestValue) {
  // One producer publishes (k, −k, k) triples; the consumer must never see a torn triple and
  // must see non-decreasing k.
  struct Triple {
    std::int64_t a{0}, b{0}, c{0};
  };
  LatestSlot<Triple> slot;
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    for (std::int64_t k = 1; k <= 2000000; ++k) slot.publish(Triple{k, -k, k});
    stop = true;
  });
  std::int64_t last = 0;
  int torn = 0, backwards = 0;
  Triple t;
  while (!stop.load()) {
    if (slot.read(t)) {
      torn += (t.b != -t.a || t.c != t.a) ? 1 : 0;
      backwards += t.a < last ? 1 : 0;
      last = t.a;
    }
  }
  producer.join();
  ASSERT_TRUE(slot.read(t));
  EXPECT_EQ(t.a, 2000000);
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
}

TEST_F(DdsStateInputTest, WithTheListenerSamplesArriveWithoutAnyPollAndBadOnesAreStillCounted) {
  // dds.odometry_handover: listener. Nobody calls poll(): Cyclone's delivering thread does, at
  // CLOCK_MONOTONIC now. Stamps on this host's monotonic clock (fixed offset 0) so the real
  // age checks apply.
  DdsStateParams p;
  p.clock.estimate = false;
  p.clock.fixed_offset_ns = 0;
  in_.reset();
  in_ = std::make_unique<DdsStateInput>(*sub_, p);
  for (int i = 0; i < 500 && in_->reader().matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  in_->enable_listener();
  ASSERT_TRUE(in_->listener_enabled());
  auto mono = [] {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * kS + ts.tv_nsec;
  };
  auto publish = [&](const RigidBodyState& x, std::int64_t stamp_ns) {
    nav_msgs_msg_dds__Odometry_ m;
    odometry_from_state(x, stamp_ns, world_, body_, m);
    EXPECT_TRUE(w_->write(&m));
  };
  // handle() counts a sample's verdict last: wait for the verdicts, not for `received`.
  auto verdicts = [&] {
    const DdsStateCounters& c = in_->counters();
    return count(c.accepted) + count(c.non_finite) + count(c.quaternion) + count(c.stamp_future) +
           count(c.stamp_too_old) + count(c.implausible) + count(c.bad_stamp) + count(c.wrong_frame);
  };
  auto wait_received = [&](std::uint64_t n) {
    for (int i = 0; i < 400 && verdicts() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return verdicts() >= n;
  };
  hal::StateMeasurement out;
  publish(state(1.0), mono());
  ASSERT_TRUE(wait_received(1));
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.x.p_W_m, Vec3(1.0, 0.0, 1.0));
  EXPECT_EQ(out.seq, 1u);
  std::int64_t offset = -1;
  EXPECT_TRUE(in_->offset_ns(offset));
  EXPECT_EQ(offset, 0);

  RigidBodyState nan_state = state(2.0);
  nan_state.q_WB.coeffs()(0) = std::nan("");
  publish(nan_state, mono());
  publish(state(3.0), mono() + 1 * kS);  // a second ahead
  publish(state(4.0), mono() - 1 * kS);  // a second old
  ASSERT_TRUE(wait_received(4));
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.seq, 1u);  // none of them
  EXPECT_EQ(out.x.p_W_m, Vec3(1.0, 0.0, 1.0));
  const DdsStateCounters& c = in_->counters();
  EXPECT_EQ(count(c.non_finite), 1u);
  EXPECT_EQ(count(c.stamp_future), 1u);
  EXPECT_EQ(count(c.stamp_too_old), 1u);
  publish(state(5.0), mono());
  ASSERT_TRUE(wait_received(5));
  ASSERT_TRUE(in_->read_latest(out));
  EXPECT_EQ(out.seq, 2u);
  EXPECT_EQ(out.x.p_W_m, Vec3(5.0, 0.0, 1.0));
  EXPECT_EQ(in_->poll_overlaps(), 0u);
}

}  // namespace
}  // namespace omav::dds
