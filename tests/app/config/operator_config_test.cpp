#include "app/config/operator_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/config_test_util.hpp"

namespace omav::config {
namespace {

const char* kGood = R"(
operator:
  socket_path: /run/omav/omav_fc.sock
  socket_mode: 0660
  socket_group: ""
  max_clients: 4
  max_line_bytes: 512
  client_timeout_s: 5.0
  trajectory_slots: 3
)";

using test::replace;

void expect_error(const std::string& yaml, const std::string& key, const std::string& what) {
  test::expect_config_error([](const YamlNode& n) { parse_operator(n); }, yaml, key, what);
}

TEST(OperatorConfig, ParsesEveryField) {
  const auto p = parse_operator(YamlNode::load_string(
                                    replace(replace(kGood, "socket_group: \"\"", "socket_group: dialout"),
                                            "max_clients: 4", "max_clients: 7"),
                                    "test.yaml"))
                     .server;
  EXPECT_EQ(p.socket_path, "/run/omav/omav_fc.sock");
  EXPECT_EQ(p.socket_mode, 0660u);  // octal, not decimal 660
  EXPECT_EQ(p.socket_group, "dialout");
  EXPECT_EQ(p.max_clients, 7);
  EXPECT_EQ(p.max_line_bytes, 512u);
  EXPECT_DOUBLE_EQ(p.client_timeout_s, 5.0);
  EXPECT_EQ(parse_operator(YamlNode::load_string(replace(kGood, "trajectory_slots: 3", "trajectory_slots: 5"),
                                                 "test.yaml"))
                .trajectory_slots,
            5);
}

TEST(OperatorConfig, TrajectorySlotsAreBetweenTwoAndSixteen) {
  // Two: one flown while the next is loaded; sixteen: flight::TrajectorySlots::kMaxSlots.
  expect_error(replace(kGood, "trajectory_slots: 3", "trajectory_slots: 1"), "operator.trajectory_slots", "[2, 16]");
  expect_error(replace(kGood, "trajectory_slots: 3", "trajectory_slots: 17"), "operator.trajectory_slots", "[2, 16]");
}

TEST(OperatorConfig, ModeIsOctalWrittenEitherWay) {
  for (const char* m : {"0640", "\"0640\"", "640", "0o640"})
    EXPECT_EQ(parse_operator(YamlNode::load_string(replace(kGood, "0660", m), "test.yaml")).server.socket_mode, 0640u)
        << m;
}

TEST(OperatorConfig, TheShippedConfigMatchesOmavCtlsDefault) {
  const auto p = parse_operator(YamlNode::load_file(std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml")).server;
  EXPECT_EQ(p.socket_path, kDefaultOperatorSocketPath);
  EXPECT_EQ(p.socket_mode, 0660u);
}

TEST(OperatorConfig, BadValuesNameTheKey) {
  expect_error(replace(kGood, "/run/omav/omav_fc.sock", "omav_fc.sock"), "operator.socket_path",
               "an absolute path of at most 107 bytes (a Unix socket address), got 'omav_fc.sock'");
  expect_error(replace(kGood, "/run/omav/omav_fc.sock", "/" + std::string(107, 'a')), "operator.socket_path",
               "an absolute path of at most 107 bytes");
  expect_error(replace(kGood, "0660", "0680"), "operator.socket_mode",
               "an octal file mode 0000..0777 (e.g. 0660), got '0680'");
  expect_error(replace(kGood, "0660", "01660"), "operator.socket_mode", "an octal file mode 0000..0777");
  expect_error(replace(kGood, "0660", "rw"), "operator.socket_mode", "got 'rw'");
  expect_error(replace(kGood, "0660", "0460"), "operator.socket_mode", "read and write for the owner");
  expect_error(replace(kGood, "0660", "0662"), "operator.socket_mode",
               "a mode without write for others (0002 lets every local user command the vehicle), got '0662'");
  expect_error(replace(kGood, "max_clients: 4", "max_clients: 0"), "operator.max_clients", "an integer in [1, 64]");
  expect_error(replace(kGood, "max_line_bytes: 512", "max_line_bytes: 10"), "operator.max_line_bytes",
               "an integer in [256, 4096]");
  // Review (h/rev2): below 256 a valid command (track with a 191-byte path) could not be sent.
  expect_error(replace(kGood, "max_line_bytes: 512", "max_line_bytes: 196"), "operator.max_line_bytes",
               "an integer in [256, 4096]");
  expect_error(replace(kGood, "client_timeout_s: 5.0", "client_timeout_s: 0"), "operator.client_timeout_s",
               "a number in [0.01, 60]");
}

TEST(OperatorConfig, UnknownKeyIsRefused) {
  try {
    parse_operator(YamlNode::load_string(replace(kGood, "socket_mode:", "socket_perm:"), "test.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "operator.socket_perm");
    EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace omav::config
