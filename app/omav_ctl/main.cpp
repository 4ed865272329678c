// omav_ctl — send one operator command to a running omav_fc and print its answer.
//   omav_ctl [--socket PATH] [--timeout S] [--config FILE] COMMAND [ARGS]
//   COMMAND: arm | disarm | takeoff [Z_M] | land | hold | goto X Y Z [YAW_RAD | QW QX QY QZ] |
//            track FILE | kill | status
// The command is checked here first (the same grammar as the server: app/ops/command_text.hpp),
// a relative track FILE is made absolute (omav_fc's folder is not ours), then it goes as one
// line over the Unix socket (docs/operator-protocol.md) and the reply is printed on stdout.
// Socket: --socket, else operator.socket_path of --config FILE, else /run/omav/omav_fc.sock.
// Exit codes: 0 accepted, 1 refused (the reason is printed), 2 usage error (bad option or
// command, unreadable --config), 3 no connection (no socket, no server, permission denied, or
// the connection ended before a full reply), 4 timeout, 5 the answer is not a protocol reply.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>

#include "app/config/operator_config.hpp"
#include "app/ops/command_text.hpp"
#include "drivers/ops/unix_command_client.hpp"

using namespace omav;

namespace {

constexpr int kExitAccepted = 0, kExitRefused = 1, kExitUsage = 2, kExitConnection = 3, kExitTimeout = 4,
              kExitProtocol = 5;

constexpr const char* kUsage =
    "usage: omav_ctl [--socket PATH] [--timeout S] [--config FILE] COMMAND [ARGS]\n"
    "  COMMAND: arm | disarm | takeoff [Z_M] | land | hold | goto X_M Y_M Z_M [YAW_RAD | QW QX QY QZ] |\n"
    "           track FILE | kill | status\n"
    "  --socket PATH  omav_fc's command socket (default: operator.socket_path of --config, else "
    "/run/omav/omav_fc.sock)\n"
    "  --timeout S    seconds for the whole exchange (default 5)\n"
    "  --config FILE  read operator.socket_path from this omav config\n"
    "exit: 0 accepted, 1 refused, 2 usage, 3 no connection, 4 timeout, 5 not a protocol reply\n"
    "protocol: docs/operator-protocol.md\n";

int usage_error(const std::string& what) {
  std::cerr << "omav_ctl: " << what << "\n" << kUsage;
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  std::string socket_path, config_path;
  double timeout_s = 5.0;
  int i = 1;
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return kExitAccepted;
    }
    if (a.rfind("--", 0) != 0) break;  // the command
    std::string name = a, value;
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
    }
    if (name != "--socket" && name != "--timeout" && name != "--config") return usage_error("unknown option " + a);
    if (eq == std::string::npos) {
      if (i + 1 >= argc) return usage_error(name + " needs a value");
      value = argv[++i];
    }
    if (name == "--socket") {
      if (value.empty()) return usage_error("--socket needs a path");
      if (value.size() > 107)  // sockaddr_un::sun_path: 108 bytes with the NUL
        return usage_error("--socket: a Unix socket path has at most 107 bytes, got " + std::to_string(value.size()));
      socket_path = value;
    } else if (name == "--config") {
      if (value.empty()) return usage_error("--config needs a file");
      config_path = value;
    } else {
      double t = 0.0;
      const auto r = std::from_chars(value.data(), value.data() + value.size(), t);
      if (r.ec != std::errc() || r.ptr != value.data() + value.size() || !std::isfinite(t) || t <= 0.0 || t > 3600.0)
        return usage_error("--timeout: expected seconds in (0, 3600], got '" + value + "'");
      timeout_s = t;
    }
  }
  if (i >= argc) return usage_error("no command given");
  // The arguments are joined with spaces (so `omav_ctl "goto 1 2 3"` works too); an empty or
  // blank one would vanish: `goto 1 "$Y" 2 3` with Y unset would fly to (1, 2, 3).
  std::string line;
  for (int k = i; k < argc; ++k) {
    const std::string w = argv[k];
    if (w.find_first_not_of(" \t") == std::string::npos)
      return usage_error("argument " + std::to_string(k - i + 1) + " is empty (an unset variable?)");
    line += (k > i ? " " : "") + w;
  }

  ops::ParsedCommand p = ops::parse_command(line);
  if (!p.ok()) return usage_error(p.message);
  if (p.command.verb == flight::OperatorVerb::kTrack && p.command.track_file[0] != '/') {
    std::error_code ec;
    const std::string abs = std::filesystem::absolute(p.command.track_file, ec).lexically_normal().string();
    if (ec) return usage_error(std::string("track: cannot make ") + p.command.track_file + " absolute: " + ec.message());
    if (abs.size() > ops::kMaxTrackFileBytes)
      return usage_error("track: FILE made absolute (" + abs + ") is " + std::to_string(abs.size()) +
                         " bytes long, at most " + std::to_string(ops::kMaxTrackFileBytes) + " fit");
    std::memcpy(p.command.track_file, abs.c_str(), abs.size() + 1);
  }

  if (socket_path.empty() && !config_path.empty()) {
    try {
      socket_path = config::parse_operator(config::YamlNode::load_file(config_path)).server.socket_path;
    } catch (const std::exception& e) {
      std::cerr << "omav_ctl: " << e.what() << "\n";
      return kExitUsage;
    }
  }
  if (socket_path.empty()) socket_path = config::kDefaultOperatorSocketPath;

  const auto r = drivers::ops::request(socket_path, ops::command_text(p.command), timeout_s);
  switch (r.status) {
    case drivers::ops::RequestStatus::kOk:
      break;
    case drivers::ops::RequestStatus::kTimeout:
      std::cerr << "omav_ctl: timeout: " << r.error << "\n";
      return kExitTimeout;
    case drivers::ops::RequestStatus::kConnectFailed:
    case drivers::ops::RequestStatus::kBroken:
      std::cerr << "omav_ctl: " << r.error << "\n";
      return kExitConnection;
  }
  std::cout << r.reply << std::flush;
  const auto kind = ops::classify_reply(std::string_view(r.reply).substr(0, r.reply.find('\n'))).kind;
  if (kind == ops::ReplyKind::kAccepted) return kExitAccepted;
  if (kind == ops::ReplyKind::kRefused) return kExitRefused;
  std::cerr << "omav_ctl: the answer is not a protocol reply (expected 'accepted ...' or 'refused: ...')\n";
  return kExitProtocol;
}
