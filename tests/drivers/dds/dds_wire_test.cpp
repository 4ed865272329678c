// omav's endpoints as another process sees them on the wire (a ROS 2 machine's view), over
// the loopback-only configuration: omav_dds_peer (dds_peer.cpp) opens every omav endpoint and
// publishes status and odometry; this process discovers it through the DDS built-in topics
// (DCPSPublication/DCPSSubscription: names, type names and QoS as sent in discovery),
// receives both topics, and reads its own Cyclone trace to show that only `lo` was used.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include <diagnostic_msgs/msg/DiagnosticStatus.h>

#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#include "tests/drivers/dds/dds_peer_state.hpp"
#include "tests/drivers/dds/dds_test_env.hpp"

extern char** environ;

namespace omav::dds {
namespace {

std::string trace_path() {
  return ::testing::TempDir() + "omav_dds_wire_trace_" + std::to_string(getpid()) + ".log";
}

struct Remote {
  std::string type_name;
  dds_reliability_kind_t reliability{};
  bool has_history{false};
  int32_t depth{0};
  bool xcdr1_only{false};
};

class DdsWire : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::remove(trace_path().c_str());
    params_ = test::loopback_params("<Tracing><Verbosity>fine</Verbosity><OutputFile>" +
                                    trace_path() + "</OutputFile></Tracing>");
    me_ = new Participant(params_);
    const std::string domain = std::to_string(params_.domain_id);
    char* argv[] = {const_cast<char*>(OMAV_DDS_PEER), const_cast<char*>(domain.c_str()),
                    const_cast<char*>("30"), nullptr};
    ASSERT_EQ(posix_spawn(&peer_, OMAV_DDS_PEER, nullptr, nullptr, argv, environ), 0);
  }
  static void TearDownTestSuite() {
    if (peer_ > 0) {
      kill(peer_, SIGTERM);
      waitpid(peer_, nullptr, 0);
    }
    delete me_;
    me_ = nullptr;
  }
  // Endpoints of other participants, by topic name, from a built-in topic, until `want` are
  // known or 10 s pass.
  static std::map<std::string, Remote> discover(dds_entity_t builtin, std::size_t want) {
    const dds_entity_t rd = dds_create_reader(me_->handle(), builtin, nullptr, nullptr);
    dds_guid_t mine{};
    dds_get_guid(me_->handle(), &mine);
    std::map<std::string, Remote> seen;
    for (int i = 0; i < 200 && seen.size() < want; ++i) {
      void* s[32] = {};
      dds_sample_info_t info[32];
      const dds_return_t n = dds_read(rd, s, info, 32, 32);
      for (dds_return_t k = 0; k < n; ++k) {
        if (!info[k].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(s[k]);
        // The endpoint's participant GUID prefix differs from ours: another participant.
        if (std::memcmp(e->participant_key.v, mine.v, 12) == 0) continue;
        Remote r;
        r.type_name = e->type_name;
        dds_duration_t b = 0;
        dds_qget_reliability(e->qos, &r.reliability, &b);
        dds_history_kind_t hk{};
        r.has_history = dds_qget_history(e->qos, &hk, &r.depth);
        uint32_t nrep = 0;
        dds_data_representation_id_t* reps = nullptr;
        if (dds_qget_data_representation(e->qos, &nrep, &reps)) {
          r.xcdr1_only = nrep == 1 && reps[0] == DDS_DATA_REPRESENTATION_XCDR1;
          dds_free(reps);
        }
        seen[e->topic_name] = r;
      }
      if (n > 0) dds_return_loan(rd, s, n);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    dds_delete(rd);
    return seen;
  }
  static DdsParams params_;
  static Participant* me_;
  static pid_t peer_;
};
DdsParams DdsWire::params_;
Participant* DdsWire::me_ = nullptr;
pid_t DdsWire::peer_ = 0;

// Written out by hand (rosidl: <pkg>::msg::dds_::<Name>_; rmw_cyclonedds_cpp: "rt" + name).
const std::map<std::string, std::string> kWriters = {
    {"rt/omav/command/reply", "std_msgs::msg::dds_::String_"},
    {"rt/omav/status", "diagnostic_msgs::msg::dds_::DiagnosticStatus_"},
    {"rt/omav/predicted_path", "nav_msgs::msg::dds_::Path_"},
    {"rt/omav/reference", "geometry_msgs::msg::dds_::PoseStamped_"},
    {"rt/omav/wrench", "geometry_msgs::msg::dds_::WrenchStamped_"},
    {"rt/omav/disturbance", "geometry_msgs::msg::dds_::WrenchStamped_"},
    {"rt/omav/actuators", "sensor_msgs::msg::dds_::JointState_"},
    {"rt/omav/odometry", "nav_msgs::msg::dds_::Odometry_"},  // the peer's plant-bridge writer
};
const std::map<std::string, std::string> kReaders = {
    {"rt/omav/odometry", "nav_msgs::msg::dds_::Odometry_"},
    {"rt/omav/command/trajectory", "trajectory_msgs::msg::dds_::MultiDOFJointTrajectory_"},
    {"rt/omav/command/pose", "geometry_msgs::msg::dds_::PoseStamped_"},
    {"rt/omav/command/operator", "std_msgs::msg::dds_::String_"},
};
const std::set<std::string> kBestEffort = {"rt/omav/odometry", "rt/omav/reference", "rt/omav/wrench",
                                           "rt/omav/disturbance", "rt/omav/actuators"};

void expect_endpoints(const std::map<std::string, Remote>& seen,
                      const std::map<std::string, std::string>& want) {
  EXPECT_EQ(seen.size(), want.size());
  for (const auto& [topic, type] : want) {
    const auto it = seen.find(topic);
    ASSERT_NE(it, seen.end()) << topic << " not discovered";
    EXPECT_EQ(it->second.type_name, type) << topic;
    const bool be = kBestEffort.count(topic) > 0;
    EXPECT_EQ(it->second.reliability, be ? DDS_RELIABILITY_BEST_EFFORT : DDS_RELIABILITY_RELIABLE) << topic;
    ASSERT_TRUE(it->second.has_history) << topic;  // Cyclone sends HISTORY in SEDP
    EXPECT_EQ(it->second.depth, be ? 5 : 10) << topic;
    EXPECT_TRUE(it->second.xcdr1_only) << topic;
  }
}

TEST_F(DdsWire, AnotherProcessSeesRos2NamesTypesAndQos) {
  expect_endpoints(discover(DDS_BUILTIN_TOPIC_DCPSPUBLICATION, kWriters.size()), kWriters);
  expect_endpoints(discover(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, kReaders.size()), kReaders);
}

TEST_F(DdsWire, StatusAndOdometryArriveFromTheOtherProcess) {
  Reader status(*me_, kStatusTopic);
  Reader odom(*me_, kOdometryTopic);
  int n_status = 0, n_odom = 0;
  OdometrySample s;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while ((n_status == 0 || n_odom == 0) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    status.take<diagnostic_msgs_msg_dds__DiagnosticStatus_>(
        [&](const diagnostic_msgs_msg_dds__DiagnosticStatus_& m, const dds_sample_info_t&) {
          ++n_status;
          EXPECT_EQ(m.level, 0);
          EXPECT_STREQ(m.name, "omav");
          ASSERT_EQ(m.values._length, 1u);
          EXPECT_STREQ(m.values._buffer[0].key, "mode");
          EXPECT_STREQ(m.values._buffer[0].value, "idle");
        });
    odom.take<nav_msgs_msg_dds__Odometry_>([&](const nav_msgs_msg_dds__Odometry_& m, const dds_sample_info_t&) {
      ++n_odom;
      EXPECT_EQ(odometry_to_sample(m, OdometryParams{}, s), OdometryError::kNone);
    });
  }
  SCOPED_TRACE("writers matched: status " + std::to_string(status.matched()) + ", odometry " +
               std::to_string(odom.matched()));
  EXPECT_GT(n_status, 0);
  ASSERT_GT(n_odom, 0);
  EXPECT_EQ(s.sender_stamp_ns, test::kPeerStamp_ns);
  EXPECT_NEAR((s.m.x.packed() - test::peer_state().packed()).norm(), 0.0, 1e-15);
}

// Once data has arrived from the peer, discovery has gone both ways and the trace holds every
// locator Cyclone used.
TEST_F(DdsWire, TraceShowsOnlyTheLoopbackInterfaceAndNoMulticast) {
  {  // data from the peer has arrived: discovery went both ways (when this case runs alone too)
    Reader status(*me_, kStatusTopic);
    bool got = false;
    for (int i = 0; i < 300 && !got; ++i) {
      status.wait(50'000'000);
      got = status.take<diagnostic_msgs_msg_dds__DiagnosticStatus_>(
                [](const diagnostic_msgs_msg_dds__DiagnosticStatus_&, const dds_sample_info_t&) {}) > 0;
    }
    ASSERT_TRUE(got);
  }
  std::ifstream f(trace_path());
  ASSERT_TRUE(f.good()) << trace_path();
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string trace = ss.str();
  EXPECT_NE(trace.find("selected interfaces: lo (index"), std::string::npos);
  EXPECT_NE(trace.find("ownip: udp/127.0.0.1"), std::string::npos);
  EXPECT_NE(trace.find("Domain/General/AllowMulticast/#text: false"), std::string::npos);
  // Every IPv4 locator in the trace except the list of the machine's interfaces and the
  // (unused: AllowMulticast false) default multicast addresses is 127.0.0.1.
  const std::regex udp(R"(udp/(\d+\.\d+\.\d+\.\d+))");
  std::istringstream lines(trace);
  std::string line;
  std::set<std::string> addresses;
  int peer_locators = 0;
  while (std::getline(lines, line)) {
    if (line.find(" interfaces: ") != std::string::npos && line.find("selected") == std::string::npos) continue;
    if (line.find("SPDP MC:") != std::string::npos || line.find("default MC:") != std::string::npos) continue;
    for (std::sregex_iterator it(line.begin(), line.end(), udp), e; it != e; ++it) {
      addresses.insert((*it)[1]);
      ++peer_locators;
    }
  }
  EXPECT_GT(peer_locators, 0);
  EXPECT_EQ(addresses, std::set<std::string>{"127.0.0.1"});
}

}  // namespace
}  // namespace omav::dds
