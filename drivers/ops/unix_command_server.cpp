#include "drivers/ops/unix_command_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace omav::drivers::ops {

namespace {

std::string errno_text(int e) { return std::strerror(e); }

bool make_address(const std::string& path, sockaddr_un* a, std::string* error) {
  std::memset(a, 0, sizeof *a);
  a->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a->sun_path) {
    *error = path + ": expected a socket path of 1.." + std::to_string(sizeof a->sun_path - 1) + " bytes, got " +
             std::to_string(path.size());
    return false;
  }
  std::memcpy(a->sun_path, path.c_str(), path.size() + 1);
  return true;
}

// Is a server answering on the socket file at `a`? 1 yes, 0 no (stale), -1 cannot tell.
int live_server(const sockaddr_un& a, std::string* why) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *why = "socket(): " + errno_text(errno);
    return -1;
  }
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  const int e = errno;
  ::close(fd);
  if (rc == 0 || e == EAGAIN || e == EINPROGRESS) return 1;
  if (e == ECONNREFUSED) return 0;
  *why = "connect(): " + errno_text(e);
  return -1;
}

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// One reply, at once; false (counted by the caller) if it did not go out whole.
bool send_all_now(int fd, const std::string& text) {
  const ssize_t n = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  return n == static_cast<ssize_t>(text.size());
}

}  // namespace

bool UnixCommandServer::start(const UnixCommandServerParams& params, LineHandler handler, std::string* error) {
  std::string dummy;
  if (error == nullptr) error = &dummy;
  if (running()) {
    *error = params.socket_path + ": the server is already running";
    return false;
  }
  if (!handler) {
    *error = params.socket_path + ": no line handler given";
    return false;
  }
  if (params.socket_mode > 0777 || params.max_clients < 1 || params.max_line_bytes < 1 ||
      !(params.client_timeout_s > 0.0) || !std::isfinite(params.client_timeout_s)) {
    *error = params.socket_path + ": expected socket_mode <= 0777, max_clients >= 1, max_line_bytes >= 1 and a "
                                  "finite client_timeout_s > 0";
    return false;
  }
  sockaddr_un addr{};
  if (!make_address(params.socket_path, &addr, error)) return false;
  const std::string& path = params.socket_path;

  gid_t gid = static_cast<gid_t>(-1);
  if (!params.socket_group.empty()) {
    std::vector<char> buf(16384);
    group g{};
    group* found = nullptr;
    const int rc = ::getgrnam_r(params.socket_group.c_str(), &g, buf.data(), buf.size(), &found);
    if (rc != 0 || found == nullptr) {
      *error = path + ": socket_group '" + params.socket_group + "' is not a group of this system" +
               (rc != 0 ? " (" + errno_text(rc) + ")" : "");
      return false;
    }
    gid = g.gr_gid;
  }

  // A file already at the path: replace it only if it is a socket nobody answers on.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      *error = path + ": exists and is not a socket (" +
               (S_ISREG(st.st_mode) ? std::string("a regular file") :
                S_ISDIR(st.st_mode) ? std::string("a directory") :
                S_ISLNK(st.st_mode) ? std::string("a symbolic link") : std::string("not a socket")) +
               "); not removed: remove it yourself or choose another operator.socket_path";
      return false;
    }
    std::string why;
    const int live = live_server(addr, &why);
    if (live == 1) {
      *error = path + ": another server answers on this socket (is omav_fc already running?); not replaced";
      return false;
    }
    if (live < 0) {
      *error = path + ": a socket file is there and cannot be probed (" + why + "); not replaced";
      return false;
    }
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
      *error = path + ": cannot remove the stale socket file: " + errno_text(errno);
      return false;
    }
  } else if (errno != ENOENT) {
    *error = path + ": " + errno_text(errno);
    return false;
  }

  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = path + ": socket(): " + errno_text(errno);
    return false;
  }
  auto fail = [&](const std::string& what, bool unlink_file) {
    *error = path + ": " + what;
    ::close(fd);
    if (unlink_file) ::unlink(path.c_str());
    return false;
  };
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    return fail("bind(): " + errno_text(errno) + (errno == ENOENT ? " (does its folder exist?)" : ""), false);
  // Mode and group before listen(): until listen() every connect() is refused.
  if (::chmod(path.c_str(), static_cast<mode_t>(params.socket_mode)) != 0)
    return fail("chmod(): " + errno_text(errno), true);
  if (gid != static_cast<gid_t>(-1) && ::chown(path.c_str(), static_cast<uid_t>(-1), gid) != 0)
    return fail("chown to group '" + params.socket_group + "': " + errno_text(errno) +
                    " (the process must be a member of the group)", true);
  struct stat mine {};
  if (::lstat(path.c_str(), &mine) != 0) return fail("lstat(): " + errno_text(errno), true);
  if (::listen(fd, 16) != 0) return fail("listen(): " + errno_text(errno), true);
  if (::pipe2(wake_fd_, O_CLOEXEC | O_NONBLOCK) != 0) return fail("pipe2(): " + errno_text(errno), true);

  p_ = params;
  handler_ = std::move(handler);
  listen_fd_ = fd;
  dev_ = mine.st_dev;
  ino_ = mine.st_ino;
  thread_ = std::thread([this] { run(); });
  return true;
}

void UnixCommandServer::stop() noexcept {
  if (!thread_.joinable()) return;
  const char b = 1;
  (void)!::write(wake_fd_[1], &b, 1);
  thread_.join();
  ::close(listen_fd_);
  ::close(wake_fd_[0]);
  ::close(wake_fd_[1]);
  listen_fd_ = wake_fd_[0] = wake_fd_[1] = -1;
  struct stat st {};
  if (::lstat(p_.socket_path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode) && st.st_dev == dev_ && st.st_ino == ino_)
    ::unlink(p_.socket_path.c_str());
  handler_ = nullptr;
}

void UnixCommandServer::run() noexcept {
  // Never a real-time thread, whoever started it.
  sched_param sp{};
  sp.sched_priority = 0;
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  (void)pthread_setname_np(pthread_self(), "omav_ops");

  struct Client {
    int fd{-1};
    std::string line;
    std::int64_t deadline_ms{0};
    PeerCredentials peer;
  };
  const std::size_t n_slots = static_cast<std::size_t>(p_.max_clients);
  std::vector<Client> clients(n_slots);
  for (auto& c : clients) c.line.reserve(p_.max_line_bytes + 1);
  std::vector<pollfd> pfds(n_slots + 2);
  std::vector<std::size_t> slot_of(n_slots + 2);
  const auto timeout_ms = static_cast<std::int64_t>(std::ceil(p_.client_timeout_s * 1000.0));
  char rx[4096];

  auto close_client = [](Client& c) {
    ::close(c.fd);
    c.fd = -1;
    c.line.clear();
  };
  auto reply_and_close = [&](Client& c, std::string text) {
    if (text.empty() || text.back() != '\n') text += '\n';
    if (!send_all_now(c.fd, text)) c_.reply_failed.fetch_add(1, std::memory_order_relaxed);
    ::shutdown(c.fd, SHUT_WR);
    close_client(c);
  };
  auto handle = [&](Client& c) {
    c_.requests.fetch_add(1, std::memory_order_relaxed);
    std::string reply;
    try {
      reply = handler_(c.line, c.peer);
    } catch (const std::exception& e) {
      reply = std::string("refused: unavailable: the command handler failed: ") + e.what();
    } catch (...) {
      reply = "refused: unavailable: the command handler failed";
    }
    reply_and_close(c, std::move(reply));
  };

  // accept() failing for want of resources (EMFILE, ENFILE, ENOBUFS) leaves the connection
  // pending and the listening socket readable: without a pause poll() would return at once,
  // forever (a busy loop on the vehicle's CPUs). Stop listening for kAcceptBackoffMs instead.
  constexpr std::int64_t kAcceptBackoffMs = 100;
  std::int64_t accept_resume_ms = 0;

  for (;;) {
    std::size_t n = 0;
    const bool accepting = now_ms() >= accept_resume_ms;
    pfds[n++] = pollfd{wake_fd_[0], POLLIN, 0};
    pfds[n++] = pollfd{listen_fd_, static_cast<short>(accepting ? POLLIN : 0), 0};
    std::int64_t next_deadline = accepting ? -1 : accept_resume_ms;
    for (std::size_t i = 0; i < n_slots; ++i) {
      if (clients[i].fd < 0) continue;
      slot_of[n] = i;
      pfds[n++] = pollfd{clients[i].fd, POLLIN, 0};
      if (next_deadline < 0 || clients[i].deadline_ms < next_deadline) next_deadline = clients[i].deadline_ms;
    }
    int wait_ms = -1;
    if (next_deadline >= 0) {
      const std::int64_t left = next_deadline - now_ms();
      wait_ms = left < 0 ? 0 : static_cast<int>(left > 60000 ? 60000 : left);
    }
    const int rc = ::poll(pfds.data(), static_cast<nfds_t>(n), wait_ms);
    if (rc < 0 && errno != EINTR) break;  // not expected; stop() still cleans up
    if (rc > 0 && (pfds[0].revents & POLLIN) != 0) break;

    // Clients first (their pfds index the slots as they were before new accepts).
    for (std::size_t k = 2; rc > 0 && k < n; ++k) {
      if (pfds[k].revents == 0) continue;
      Client& c = clients[slot_of[k]];
      if (c.fd < 0) continue;
      const ssize_t got = ::recv(c.fd, rx, sizeof rx, MSG_DONTWAIT);
      if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (got <= 0) {  // closed or vanished before its '\n': nothing is handed on
        if (!c.line.empty() || got < 0) c_.incomplete.fetch_add(1, std::memory_order_relaxed);
        close_client(c);
        continue;
      }
      for (ssize_t j = 0; j < got && c.fd >= 0; ++j) {
        if (rx[j] == '\n') {
          handle(c);
        } else {
          c.line.push_back(rx[j]);
          if (c.line.size() > p_.max_line_bytes) {
            c_.too_long.fetch_add(1, std::memory_order_relaxed);
            reply_and_close(c, "refused: line_too_long: a request line is at most " +
                                   std::to_string(p_.max_line_bytes) + " bytes before its newline");
          }
        }
      }
    }

    if (rc > 0 && (pfds[1].revents & POLLIN) != 0) {
      for (;;) {
        const int cfd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (cfd < 0) {
          if (errno != EAGAIN && errno != EINTR) {
            c_.accept_failed.fetch_add(1, std::memory_order_relaxed);
            accept_resume_ms = now_ms() + kAcceptBackoffMs;
          }
          break;
        }
        c_.connections.fetch_add(1, std::memory_order_relaxed);
        Client* free_slot = nullptr;
        for (auto& c : clients)
          if (c.fd < 0) {
            free_slot = &c;
            break;
          }
        if (free_slot == nullptr) {
          c_.too_many_clients.fetch_add(1, std::memory_order_relaxed);
          Client tmp;
          tmp.fd = cfd;
          reply_and_close(tmp, "refused: too_many_clients: " + std::to_string(p_.max_clients) +
                                   " clients are connected; try again");
          continue;
        }
        free_slot->fd = cfd;
        free_slot->line.clear();
        free_slot->deadline_ms = now_ms() + timeout_ms;
        ucred cred{};
        socklen_t len = sizeof cred;
        if (::getsockopt(cfd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0)
          free_slot->peer = PeerCredentials{cred.pid, cred.uid, cred.gid};
        else
          free_slot->peer = PeerCredentials{};
      }
    }

    const std::int64_t t = now_ms();
    for (auto& c : clients)
      if (c.fd >= 0 && t >= c.deadline_ms) {
        c_.timeouts.fetch_add(1, std::memory_order_relaxed);
        reply_and_close(c, "refused: timeout: no complete request line within " + std::to_string(timeout_ms) +
                               " ms");
      }
  }
  for (auto& c : clients)
    if (c.fd >= 0) close_client(c);
}

}  // namespace omav::drivers::ops
