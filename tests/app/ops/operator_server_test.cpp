// omav_fc's operator interface end to end: OperatorServer on a temp socket with a fake flight
// handler, and the omav_ctl binary against it (its exit codes).
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "app/config/operator_config.hpp"
#include "app/ops/command_text.hpp"
#include "app/ops/operator_server.hpp"
#include "app/ops/status_text.hpp"
#include "drivers/ops/unix_command_client.hpp"

namespace ops = omav::ops;
namespace dops = omav::drivers::ops;
namespace fs = std::filesystem;
using omav::flight::CommandRefusal;
using omav::flight::CommandReply;
using omav::flight::OperatorCommand;
using omav::flight::OperatorVerb;

namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/omav_ctl_test_XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& n) const { return path + "/" + n; }
};

// A stand-in for the mode machine: disarmed until `arm`; takeoff only when armed; goto
// beyond 100 m is infeasible. Records what it got.
struct FakeFlight {
  std::mutex mu;
  std::vector<OperatorCommand> got;
  bool armed{false};
  CommandReply handle(const OperatorCommand& c) {
    std::lock_guard<std::mutex> g(mu);
    got.push_back(c);
    CommandReply r;  // id and verb left for OperatorServer to fill
    auto refuse = [&](CommandRefusal why, const char* detail) {
      r.refusal = why;
      std::snprintf(r.detail, sizeof r.detail, "%s", detail);
    };
    switch (c.verb) {
      case OperatorVerb::kArm:
        armed = true;
        break;
      case OperatorVerb::kTakeoff:
        if (!armed) refuse(CommandRefusal::kInvalidInMode, "takeoff needs mode armed, mode is disarmed");
        break;
      case OperatorVerb::kGoto:
        if (c.goto_p_W_m.norm() > 100.0) refuse(CommandRefusal::kInfeasible, "2 m beyond the position bound");
        break;
      default:
        break;
    }
    return r;
  }
  std::vector<OperatorCommand> seen() {
    std::lock_guard<std::mutex> g(mu);
    return got;
  }
};

struct Served {
  TempDir dir;
  FakeFlight flight;
  ops::OperatorServer server;
  std::string socket;
  explicit Served(bool with_handlers = true) : socket(dir.file("fc.sock")) {
    if (with_handlers) {
      server.set_command_handler([this](const OperatorCommand& c) { return flight.handle(c); });
      server.set_status_handler([] {
        ops::StatusSnapshot s;
        s.t_s = 12.5;
        std::snprintf(s.mode, sizeof s.mode, "hold");
        s.armed = true;
        return ops::status_text(s);
      });
    }
    dops::UnixCommandServerParams p;
    p.socket_path = socket;
    std::string err;
    EXPECT_TRUE(server.start(p, &err)) << err;
  }
  std::string ask(const std::string& line) {
    const auto r = dops::request(socket, line, 2.0);
    EXPECT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
    return r.reply;
  }
};

struct CtlRun {
  int exit_code{-1};
  std::string out;
};

// Runs omav_ctl with `args` (stdout and stderr together).
CtlRun omav_ctl(const std::string& args) {
  const std::string cmd = std::string(OMAV_BINARY_DIR) + "/app/omav_ctl/omav_ctl " + args + " 2>&1";
  CtlRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 512> b{};
  while (std::fgets(b.data(), static_cast<int>(b.size()), p) != nullptr) r.out += b.data();
  const int st = ::pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace

TEST(OperatorServer, AcceptedCommandsReachTheHandlerParsedWithFreshIds) {
  Served s;
  EXPECT_EQ(s.ask("arm"), "accepted arm id=1\n");
  EXPECT_EQ(s.ask("takeoff 1.5"), "accepted takeoff id=2\n");
  EXPECT_EQ(s.ask("goto 1 2 3 0.5"), "accepted goto id=3\n");
  const auto got = s.flight.seen();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].verb, OperatorVerb::kArm);
  EXPECT_EQ(got[1].takeoff_height_m, 1.5);
  EXPECT_EQ(got[2].goto_p_W_m, omav::Vec3(1, 2, 3));
  EXPECT_EQ(got[2].goto_yaw_rad, 0.5);
  EXPECT_EQ(got[2].id, 3u);
}

TEST(OperatorServer, RefusalsCarryTheHandlersReasonName) {
  Served s;
  EXPECT_EQ(s.ask("takeoff"), "refused: invalid_in_mode: takeoff needs mode armed, mode is disarmed\n");
  EXPECT_EQ(s.ask("goto 200 0 1"), "refused: infeasible: 2 m beyond the position bound\n");
  EXPECT_EQ(s.flight.seen().size(), 2u);
}

TEST(OperatorServer, MalformedLinesNeverReachTheHandler) {
  Served s;
  EXPECT_EQ(s.ask("fly away"),
            "refused: malformed: unknown command 'fly' (expected one of: arm, disarm, takeoff, land, hold, goto, "
            "track, kill, status)\n");
  EXPECT_EQ(s.ask("goto 1 2"),
            "refused: malformed: goto: expected 3, 4 or 7 numbers (usage: goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ]), "
            "got 2\n");
  EXPECT_EQ(s.ask("goto 1 nan 3"), "refused: bad_argument: goto: argument 2 (Y_M) 'nan' is not finite\n");
  EXPECT_EQ(s.ask("track fig8.csv"),
            "refused: bad_argument: track: FILE must be an absolute path over the socket, got fig8.csv (omav_ctl "
            "makes a relative FILE absolute)\n");
  EXPECT_EQ(s.ask(std::string(600, 'k')).rfind("refused: line_too_long: a request line is at most 512 bytes", 0), 0u);
  EXPECT_TRUE(s.flight.seen().empty());
}

TEST(OperatorServer, StatusPrintsTheSnapshotAfterTheAcceptedLine) {
  Served s;
  const std::string r = s.ask("status");
  EXPECT_EQ(r.rfind("accepted status id=1\nt_s: 12.500\nmode: hold\narmed: yes\n", 0), 0u) << r;
  EXPECT_NE(r.find("\ncommands_refused: 0\n"), std::string::npos) << r;
  EXPECT_TRUE(s.flight.seen().empty());  // status does not go to the flight handler
}

TEST(OperatorServer, WithoutHandlersRequestsAreRefusedUnavailable) {
  Served s(false);
  EXPECT_EQ(s.ask("arm"), "refused: unavailable: no command handler is connected\n");
  EXPECT_EQ(s.ask("status"), "refused: unavailable: no status source is connected\n");
}

TEST(OperatorServer, AThrowingHandlerIsRefusedAndTheServerGoesOn) {
  TempDir d;
  ops::OperatorServer server;
  std::atomic<int> calls{0};
  server.set_command_handler([&](const OperatorCommand&) -> CommandReply {
    if (calls++ == 0) throw std::runtime_error("queue full");
    return CommandReply{};
  });
  std::vector<std::string> log;
  server.set_log([&](const std::string& l) { log.push_back(l); });
  dops::UnixCommandServerParams p;
  p.socket_path = d.file("fc.sock");
  std::string err;
  ASSERT_TRUE(server.start(p, &err)) << err;
  EXPECT_EQ(dops::request(p.socket_path, "hold", 2.0).reply,
            "refused: unavailable: the command handler failed: queue full\n");
  EXPECT_EQ(dops::request(p.socket_path, "hold", 2.0).reply, "accepted hold id=2\n");
  server.stop();
  ASSERT_EQ(log.size(), 2u);
  const std::string who = "operator: uid " + std::to_string(::getuid()) + " pid " + std::to_string(::getpid());
  EXPECT_EQ(log[0], who + ": hold -> refused: unavailable: the command handler failed: queue full");
  EXPECT_EQ(log[1], who + ": hold -> accepted hold id=2");
}

TEST(OperatorServer, AHandlerThatCouldNotReachTheFlightStepAnswersUnavailableInItsOwnWords) {
  // omav_fc's handler throws HandlerUnavailable when its command did not reach the flight step
  // (threads not running, not taken in time): the reason is `unavailable`, the text its own.
  TempDir d;
  ops::OperatorServer server;
  server.set_command_handler([&](const OperatorCommand&) -> CommandReply {
    throw ops::HandlerUnavailable("the flight step did not take the command within 100 ms; withdrawn");
  });
  dops::UnixCommandServerParams p;
  p.socket_path = d.file("fc.sock");
  std::string err;
  ASSERT_TRUE(server.start(p, &err)) << err;
  EXPECT_EQ(dops::request(p.socket_path, "land", 2.0).reply,
            "refused: unavailable: the flight step did not take the command within 100 ms; withdrawn\n");
  server.stop();
}

TEST(OperatorServer, LogShowsControlBytesAsQuestionMarks) {
  ops::OperatorServer server;
  std::string logged;
  server.set_log([&](const std::string& l) { logged = l; });
  server.handle_line("kill\x1b[2J");
  EXPECT_NE(logged.find(": kill?[2J -> refused: malformed: control character 0x1B"), std::string::npos) << logged;
}

// Review (h/rev2): unknown numbers print as "nan" (docs), also a NaN with its sign bit set
// (x86's default NaN, what 0/0 gives), which printf writes "-nan".
TEST(StatusText, UnknownNumbersPrintAsNanWhateverTheirSignBit) {
  ops::StatusSnapshot s;
  const double neg_nan = std::copysign(std::numeric_limits<double>::quiet_NaN(), -1.0);
  s.p_W_m = omav::Vec3(neg_nan, 1.0, neg_nan);
  s.q_WB = omav::Quat(neg_nan, neg_nan, neg_nan, neg_nan);
  s.state_age_s = neg_nan;
  const std::string t = ops::status_text(s);
  EXPECT_EQ(t.find("-nan"), std::string::npos) << t;
  EXPECT_NE(t.find("\nposition_W_m: nan 1.000 nan\n"), std::string::npos) << t;
  EXPECT_NE(t.find("\nattitude_WB: nan nan nan nan\nyaw_deg: nan\n"), std::string::npos) << t;
  EXPECT_NE(t.find("\nstate_age_s: nan\n"), std::string::npos) << t;
  EXPECT_NE(t.find("\nreference_W_m: nan nan nan\n"), std::string::npos) << t;  // the defaults
  EXPECT_EQ(t.rfind("t_s: 0.000\nmode: unknown\narmed: no\n", 0), 0u) << t;
}

TEST(OmavCtl, ExitCodesSayAcceptedRefusedUsageConnectionTimeoutProtocol) {
  Served s;
  const std::string sock = "--socket " + s.socket + " ";
  CtlRun r = omav_ctl(sock + "arm");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out, "accepted arm id=1\n");
  r = omav_ctl(sock + "goto 200 0 1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out, "refused: infeasible: 2 m beyond the position bound\n");
  r = omav_ctl(sock + "goto -1 -2 1");  // negative numbers are arguments, not options
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(s.flight.seen().back().goto_p_W_m, omav::Vec3(-1, -2, 1));
  r = omav_ctl(sock + "--timeout=2 status");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\nmode: hold\n"), std::string::npos) << r.out;

  // Usage errors: checked before any connection (the server sees nothing).
  const std::size_t before = s.flight.seen().size();
  for (const char* bad : {"fly", "goto 1 2", "takeoff 0", "", "--timeout 0 arm", "--timeout x arm", "--bogus arm",
                          "--socket"}) {
    r = omav_ctl(sock + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("usage: omav_ctl"), std::string::npos) << r.out;
  }
  EXPECT_EQ(omav_ctl(sock + "goto 1 2").out.rfind("omav_ctl: goto: expected 3, 4 or 7 numbers", 0), 0u);
  EXPECT_EQ(s.flight.seen().size(), before);

  // No server at the path: connection failure.
  r = omav_ctl("--socket " + s.dir.file("none.sock") + " arm");
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("cannot connect: No such file or directory (is omav_fc running?)"), std::string::npos) << r.out;
  EXPECT_EQ(omav_ctl("--help").exit_code, 0);
}

// Review (h/rev2): an empty argument (an unset shell variable) must not vanish when the words
// are joined (`goto 1 "" 2 3` flew to (1, 2, 3)); an empty --config must not fall back to the
// default socket silently; a --socket beyond sun_path is a usage error, not "no connection".
TEST(OmavCtl, EmptyOrBlankArgumentsAndBadSocketOrConfigAreUsageErrors) {
  Served s;
  const std::string sock = "--socket " + s.socket + " ";
  CtlRun r = omav_ctl(sock + "goto 1 '' 2 3");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("omav_ctl: argument 3 is empty (an unset variable?)", 0), 0u) << r.out;
  r = omav_ctl(sock + "takeoff ''");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = omav_ctl(sock + "goto 1 ' ' 2 3");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("omav_ctl: argument 3 is empty", 0), 0u) << r.out;
  r = omav_ctl(sock + "track 'my fig8.csv'");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("(FILE is one word: a path with spaces or tabs cannot be given)"), std::string::npos) << r.out;
  r = omav_ctl("--socket /" + std::string(107, 's') + " hold");  // sun_path: 108 bytes with the NUL
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("omav_ctl: --socket: a Unix socket path has at most 107 bytes, got 108", 0), 0u) << r.out;
  r = omav_ctl("--config= hold");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("omav_ctl: --config needs a file", 0), 0u) << r.out;
  EXPECT_TRUE(s.flight.seen().empty());
  r = omav_ctl(sock + "goto 1 2 3");  // the words still arrive
  EXPECT_EQ(r.exit_code, 0) << r.out;
  r = omav_ctl(sock + "'goto 1 2 4'");  // and a command given as one argument
  EXPECT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(s.flight.seen().size(), 2u);
  EXPECT_EQ(s.flight.seen().back().goto_p_W_m, omav::Vec3(1, 2, 4));
}

TEST(OmavCtl, TimeoutAndNonProtocolAnswer) {
  TempDir d;
  // A server that answers slowly, then one that answers something else.
  dops::UnixCommandServer slow, odd;
  dops::UnixCommandServerParams p;
  p.socket_path = d.file("slow.sock");
  std::string err;
  ASSERT_TRUE(slow.start(p,
                         [](std::string_view, const dops::PeerCredentials&) {
                           std::this_thread::sleep_for(std::chrono::milliseconds(800));
                           return std::string("accepted arm id=1");
                         },
                         &err))
      << err;
  CtlRun r = omav_ctl("--socket " + p.socket_path + " --timeout 0.2 arm");
  EXPECT_EQ(r.exit_code, 4) << r.out;
  EXPECT_NE(r.out.find("omav_ctl: timeout: " + p.socket_path + ": no complete reply within 0.2 s\n"), std::string::npos)
      << r.out;  // review (h/rev2): was "0.200000 s"
  p.socket_path = d.file("odd.sock");
  ASSERT_TRUE(odd.start(p, [](std::string_view, const dops::PeerCredentials&) { return std::string("hello"); }, &err))
      << err;
  r = omav_ctl("--socket " + p.socket_path + " arm");
  EXPECT_EQ(r.exit_code, 5) << r.out;
  EXPECT_NE(r.out.find("not a protocol reply"), std::string::npos) << r.out;
}

TEST(OmavCtl, RelativeTrackFileIsSentAbsolute) {
  Served s;
  const fs::path cwd = fs::current_path();
  const CtlRun r = omav_ctl("--socket " + s.socket + " track sub/../fig8.csv");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(s.flight.seen().size(), 1u);
  EXPECT_EQ(std::string(s.flight.seen()[0].track_file), (cwd / "fig8.csv").string());
}

TEST(OmavCtl, SocketPathComesFromConfigWhenGiven) {
  Served s;
  TempDir d;
  const std::string cfg = d.file("ops.yaml");
  std::ofstream(cfg) << "operator:\n  socket_path: " << s.socket
                     << "\n  socket_mode: 0660\n  socket_group: \"\"\n  max_clients: 4\n  max_line_bytes: 512\n"
                        "  client_timeout_s: 5.0\n  trajectory_slots: 3\n";
  CtlRun r = omav_ctl("--config " + cfg + " hold");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out, "accepted hold id=1\n");
  std::ofstream(cfg) << "operator:\n  socket_pth: /x\n";
  r = omav_ctl("--config " + cfg + " hold");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("operator.socket_pth: unknown key"), std::string::npos) << r.out;
  // Without --socket and --config: the shipped default path.
  r = omav_ctl("hold");
  EXPECT_NE(r.out.find(std::string(omav::config::kDefaultOperatorSocketPath) + ": cannot connect"), std::string::npos)
      << r.out;
}
