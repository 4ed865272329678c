#include "drivers/ops/unix_command_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

namespace omav::drivers::ops {

const char* to_string(RequestStatus s) noexcept {
  switch (s) {
    case RequestStatus::kOk: return "ok";
    case RequestStatus::kConnectFailed: return "connect_failed";
    case RequestStatus::kBroken: return "broken";
    case RequestStatus::kTimeout: return "timeout";
  }
  return "unknown";
}

namespace {
using Clock = std::chrono::steady_clock;

int remaining_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>(left > 3600000 ? 3600000 : left);
}
}  // namespace

RequestResult request(const std::string& socket_path, const std::string& line, double timeout_s,
                      std::size_t max_reply_bytes) {
  RequestResult r;
  const double t = std::isfinite(timeout_s) && timeout_s > 0.0 ? timeout_s : 0.0;
  const auto deadline = Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(t * 1e6));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof a.sun_path) {
    r.error = socket_path + ": expected a socket path of 1.." + std::to_string(sizeof a.sun_path - 1) + " bytes";
    return r;
  }
  std::memcpy(a.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    r.error = socket_path + ": socket(): " + std::strerror(errno);
    return r;
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};

  // A Unix connect() completes at once or fails with EAGAIN (the listen backlog is full).
  for (;;) {
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) break;
    if (errno == EINTR) continue;
    if (errno != EAGAIN) {
      r.error = socket_path + ": cannot connect: " + std::strerror(errno) +
                (errno == ENOENT || errno == ECONNREFUSED ? " (is omav_fc running?)" : "") +
                (errno == EACCES ? " (the socket's mode and group decide who may command)" : "");
      return r;
    }
    if (remaining_ms(deadline) == 0) {
      r.status = RequestStatus::kTimeout;
      r.error = socket_path + ": the server accepts no connection (backlog full) within the timeout";
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  const std::string out = line + "\n";
  std::size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::send(fd, out.data() + sent, out.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) {
      pollfd p{fd, POLLOUT, 0};
      const int ms = remaining_ms(deadline);
      if (ms == 0 || ::poll(&p, 1, ms) == 0) {
        r.status = RequestStatus::kTimeout;
        r.error = socket_path + ": the request could not be sent within the timeout";
        return r;
      }
      continue;
    }
    break;  // EPIPE / ECONNRESET: the server closed early; its reply may still be readable
  }

  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      r.reply.append(buf, static_cast<std::size_t>(n));
      if (r.reply.size() > max_reply_bytes) {
        r.status = RequestStatus::kBroken;
        r.error = socket_path + ": reply longer than " + std::to_string(max_reply_bytes) + " bytes";
        return r;
      }
      continue;
    }
    // EOF, or a reset after the server closed with our unread bytes (overlong line): the reply
    // is complete if it ends in '\n'.
    if (n == 0 || (n < 0 && (errno == ECONNRESET || errno == EPIPE))) break;
    if (errno == EINTR) continue;
    if (errno != EAGAIN) {
      r.status = RequestStatus::kBroken;
      r.error = socket_path + ": " + std::strerror(errno);
      return r;
    }
    pollfd p{fd, POLLIN, 0};
    const int ms = remaining_ms(deadline);
    if (ms == 0 || ::poll(&p, 1, ms) == 0) {
      r.status = RequestStatus::kTimeout;
      char secs[32];
      std::snprintf(secs, sizeof secs, "%g", t);  // "0.2", not std::to_string's "0.200000"
      r.error = socket_path + ": no complete reply within " + secs + " s";
      return r;
    }
  }
  if (r.reply.empty() || r.reply.back() != '\n') {
    r.status = RequestStatus::kBroken;
    r.error = socket_path + ": the server closed the connection before a complete reply";
    return r;
  }
  r.status = RequestStatus::kOk;
  return r;
}

}  // namespace omav::drivers::ops
