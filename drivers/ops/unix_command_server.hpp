#pragma once
// A line-based command server on a Unix-domain stream socket (issue 12 item 4; protocol in
// docs/operator-protocol.md). It knows nothing of the command words: each request line goes
// to the LineHandler, whose text is sent back. app/ops/operator_server.hpp joins it to the
// grammar and to the composer's command/status handlers.
//
// Wire: one request per connection. The client connects, sends ONE line ending in '\n'
// (at most max_line_bytes before it), and reads the reply until the server closes. A line
// without its '\n' (the client closed or vanished mid-line) is never handed on. A longer line
// gets "refused: line_too_long: ...", a client over max_clients "refused: too_many_clients:
// ...", a client that sends no complete line within client_timeout_s "refused: timeout: ...";
// each then is closed. If accept() fails for want of resources (no file descriptor left), the
// server stops accepting for 100 ms (the pending client waits) rather than spin. Replies are written with MSG_NOSIGNAL (a vanished client is counted,
// never a SIGPIPE) and must fit the socket's send buffer (they are < 4 KiB; a reply that does
// not go out at once is dropped and counted).
//
// Permissions: the socket file gets `socket_mode` (and `socket_group`, if set) between bind()
// and listen(), so no one connects before they apply. Whoever may write the file may command:
// mode and group decide it. A stale socket file (no server answers on it) is replaced; a live
// one (another server answers) or anything that is not a socket is left alone and start()
// fails saying so. stop() removes the socket file if it is still the one this server bound.
//
// Threads: start() spawns one thread that runs poll() over the listening socket and the
// clients, sets itself SCHED_OTHER (whatever the starting thread's policy) and is named
// "omav_ops". Handlers run in that thread, one at a time; they must return in bounded time
// (the server serves no other client meanwhile). The heap is used in that thread only, bounded
// by max_clients x max_line_bytes plus the replies. Not for real-time threads: start()/stop()
// block (stop() joins).
#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

namespace omav::drivers::ops {

struct UnixCommandServerParams {
  std::string socket_path{"/run/omav/omav_fc.sock"};
  std::uint32_t socket_mode{0660};   // file mode of the socket (octal in the config)
  std::string socket_group;          // group of the socket file; "" = the process's group
  int max_clients{4};                // connections served at once; more are refused
  std::size_t max_line_bytes{512};   // request line length without its '\n'
  double client_timeout_s{5.0};      // a client must send its line within this
};

/// The client's credentials (SO_PEERCRED), for the handler's log.
struct PeerCredentials {
  pid_t pid{0};
  uid_t uid{0};
  gid_t gid{0};
};

/// Counters, written by the server thread, readable from any thread (relaxed).
struct UnixCommandServerCounters {
  std::atomic<std::uint64_t> connections{0}, requests{0}, too_long{0}, too_many_clients{0},
      timeouts{0}, incomplete{0}, reply_failed{0}, accept_failed{0};
};

class UnixCommandServer {
 public:
  /// Called with the request line (without '\n'); returns the reply (a '\n' is appended if it
  /// has none). Runs in the server thread.
  using LineHandler = std::function<std::string(std::string_view line, const PeerCredentials& peer)>;

  UnixCommandServer() = default;
  UnixCommandServer(const UnixCommandServer&) = delete;
  UnixCommandServer& operator=(const UnixCommandServer&) = delete;
  ~UnixCommandServer() { stop(); }

  /// Bind, set the mode (and group), listen, start the thread. False with `error` set ("PATH:
  /// what went wrong") if the path is too long for sun_path (107 bytes), its folder is missing,
  /// it exists and is not a socket, another server answers on it, a permission or the group is
  /// refused, or the server is already running. Start-up only.
  bool start(const UnixCommandServerParams& params, LineHandler handler, std::string* error);
  /// Stop the thread, close every client, remove the socket file (if still ours). Idempotent.
  void stop() noexcept;
  bool running() const noexcept { return thread_.joinable(); }
  const UnixCommandServerCounters& counters() const noexcept { return c_; }
  const std::string& socket_path() const noexcept { return p_.socket_path; }

 private:
  void run() noexcept;
  UnixCommandServerParams p_;
  LineHandler handler_;
  int listen_fd_{-1};
  int wake_fd_[2]{-1, -1};   // self-pipe: stop() writes, poll() wakes
  dev_t dev_{0};
  ino_t ino_{0};             // the socket file this server bound (removed only if unchanged)
  std::thread thread_;
  UnixCommandServerCounters c_;
};

}  // namespace omav::drivers::ops
