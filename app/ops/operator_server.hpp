#pragma once
// omav_fc's operator interface (issue 12 item 4; docs/operator-protocol.md): the Unix-socket
// line server (drivers/ops/unix_command_server.hpp) joined to the command grammar
// (command_text.hpp) and to the handlers the composer supplies.
//
// Use (the composer, at start-up, before the real-time threads fly):
//   ops::OperatorServer ops;
//   ops.set_command_handler([&](const flight::OperatorCommand& c) { return ...; });
//   ops.set_status_handler([&] { return ops::status_text(snapshot()); });
//   ops.set_log([&](const std::string& line) { std::cerr << line << "\n"; });   // optional
//   if (!ops.start(config::parse_operator(root).server, &err)) { report err; exit 2; }
//   ... fly ...
//   ops.stop();   // before the handlers' captures die; removes the socket file
// Handlers run in the server's SCHED_OTHER thread, one request at a time, and must return in
// bounded time; they reach the real-time threads only through lock-free queues of their own.
// The command handler gets a parsed, checked command with a fresh id (1, 2, ...); its reply's
// id/verb are filled from the command if left 0/kNone. `track FILE` arrives with an absolute
// FILE (a relative one is refused here: the server's folder is not the client's) and
// track_slot -1: loading the trajectory and choosing the slot is the handler's job.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "app/flight/operator_command.hpp"
#include "drivers/ops/unix_command_server.hpp"

namespace omav::ops {

/// Thrown by a command handler whose command did not reach the flight step (e.g. the flight
/// threads are not running, or did not take it in time): the reply is
/// "refused: unavailable: WHAT". Any other exception is "refused: unavailable: the command
/// handler failed: WHAT".
class HandlerUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OperatorServer {
 public:
  using CommandHandler = std::function<flight::CommandReply(const flight::OperatorCommand&)>;
  using StatusHandler = std::function<std::string()>;
  using LogSink = std::function<void(const std::string&)>;

  OperatorServer() = default;
  OperatorServer(const OperatorServer&) = delete;
  OperatorServer& operator=(const OperatorServer&) = delete;
  ~OperatorServer() { stop(); }

  /// Set before start() (not while running). Without one, its requests are refused
  /// ("refused: unavailable: ...").
  void set_command_handler(CommandHandler h) { command_ = std::move(h); }
  void set_status_handler(StatusHandler h) { status_ = std::move(h); }
  /// One line per request: "uid U pid P: REQUEST -> FIRST REPLY LINE".
  void set_log(LogSink s) { log_ = std::move(s); }

  /// The full reply text to one request line (what goes on the wire, ending in '\n').
  /// Called by the server thread; public for omav_sim-style in-process use and the tests.
  std::string handle_line(std::string_view line, const drivers::ops::PeerCredentials& peer = {});

  bool start(const drivers::ops::UnixCommandServerParams& params, std::string* error);
  void stop() noexcept { server_.stop(); }
  bool running() const noexcept { return server_.running(); }
  const drivers::ops::UnixCommandServer& server() const noexcept { return server_; }

 private:
  CommandHandler command_;
  StatusHandler status_;
  LogSink log_;
  std::uint32_t next_id_{1};
  drivers::ops::UnixCommandServer server_;
};

}  // namespace omav::ops
