// The Unix-socket line server and its client (drivers/ops): one line per connection, bounded
// lines and clients, file mode, stale-socket replacement, cleanup on stop.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <grp.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/ops/unix_command_client.hpp"
#include "drivers/ops/unix_command_server.hpp"

namespace dops = omav::drivers::ops;
namespace fs = std::filesystem;

namespace {

// A fresh folder under /tmp (sun_path is 108 bytes: the build tree may be too deep).
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/omav_ops_test_XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
};

// Echoes "got: LINE" and records every line it was handed.
struct EchoHandler {
  std::mutex mu;
  std::vector<std::string> lines;
  std::atomic<int> delay_ms{0};
  dops::UnixCommandServer::LineHandler fn() {
    return [this](std::string_view line, const dops::PeerCredentials& peer) {
      {
        std::lock_guard<std::mutex> g(mu);
        lines.emplace_back(line);
      }
      if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms.load()));
      return "got: " + std::string(line) + " uid=" + std::to_string(peer.uid);
    };
  }
  std::vector<std::string> seen() {
    std::lock_guard<std::mutex> g(mu);
    return lines;
  }
};

dops::UnixCommandServerParams params_for(const std::string& path) {
  dops::UnixCommandServerParams p;
  p.socket_path = path;
  p.socket_mode = 0660;
  p.max_clients = 4;
  p.max_line_bytes = 64;
  p.client_timeout_s = 2.0;
  return p;
}

// A raw client: connected fd (blocking), or -1.
int connect_raw(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  timeval tv{3, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

// Everything the server sends until it closes (or 3 s pass).
std::string read_all(int fd) {
  std::string out;
  char b[512];
  for (;;) {
    const ssize_t n = ::recv(fd, b, sizeof b, 0);
    if (n <= 0) break;
    out.append(b, static_cast<std::size_t>(n));
  }
  return out;
}

void send_raw(int fd, const std::string& s) { (void)!::send(fd, s.data(), s.size(), MSG_NOSIGNAL); }

// Polls `pred` for up to 2 s.
template <class Pred>
bool eventually(Pred pred) {
  for (int i = 0; i < 200; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

}  // namespace

TEST(UnixCommandServer, OneLinePerConnectionGetsTheHandlersReply) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  const auto r = dops::request(d.file("fc.sock"), "arm", 2.0);
  ASSERT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
  EXPECT_EQ(r.reply, "got: arm uid=" + std::to_string(::getuid()) + "\n");
  EXPECT_EQ(h.seen(), std::vector<std::string>{"arm"});
  EXPECT_EQ(s.counters().requests.load(), 1u);
}

TEST(UnixCommandServer, SocketFileGetsTheConfiguredMode) {
  TempDir d;
  EchoHandler h;
  for (const std::uint32_t mode : {0600u, 0660u, 0640u}) {
    dops::UnixCommandServer s;
    auto p = params_for(d.file("fc.sock"));
    p.socket_mode = mode;
    std::string err;
    ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
    struct stat st {};
    ASSERT_EQ(::lstat(p.socket_path.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777u, mode) << std::oct << (st.st_mode & 0777u);
    s.stop();
  }
}

// Connects as user/group nobody (65534) from a child process; 0 connected, 1 EACCES,
// 2 another error, 3 could not drop privileges. The child makes only system calls (no heap:
// the parent has threads).
int connect_as_nobody(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    ::_exit(rc == 0 ? 0 : errno == EACCES ? 1 : 2);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 4;
}

TEST(UnixCommandServer, ClientWithoutWritePermissionCannotCommand) {
  TempDir d;
  ASSERT_EQ(::chmod(d.path.c_str(), 0755), 0);  // the folder does not decide: the socket's mode does
  EchoHandler h;
  if (::geteuid() == 0) {
    // As root the kernel check is observed from a child that drops to nobody: with the
    // socket's mode 0600 (nobody is "others") it is refused, with 0606 (a control) it connects.
    for (const std::uint32_t mode : {0600u, 0606u}) {
      dops::UnixCommandServer s;
      auto p = params_for(d.file("fc.sock"));
      p.socket_mode = mode;
      std::string err;
      ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
      EXPECT_EQ(connect_as_nobody(p.socket_path), mode == 0600u ? 1 : 0) << std::oct << mode;
    }
    return;
  }
  // Not root: a mode without owner write locks ourselves out (the kernel enforces the mode).
  dops::UnixCommandServer s;
  auto p = params_for(d.file("fc.sock"));
  p.socket_mode = 0400;
  std::string err;
  ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
  const auto r = dops::request(p.socket_path, "kill", 1.0);
  EXPECT_EQ(r.status, dops::RequestStatus::kConnectFailed);
  EXPECT_NE(r.error.find("Permission denied"), std::string::npos) << r.error;
  EXPECT_TRUE(h.seen().empty());
}

TEST(UnixCommandServer, SocketGroupIsAppliedOrAnUnknownGroupRefused) {
  TempDir d;
  EchoHandler h;
  auto p = params_for(d.file("fc.sock"));
  p.socket_group = "omav_no_such_group_x";
  dops::UnixCommandServer s;
  std::string err;
  EXPECT_FALSE(s.start(p, h.fn(), &err));
  EXPECT_NE(err.find("socket_group 'omav_no_such_group_x' is not a group of this system"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(p.socket_path));
  // A group other than our primary one, where we may chown to it (root: any; else a
  // supplementary group).
  gid_t target = static_cast<gid_t>(-1);
  if (::geteuid() == 0) {
    target = ::getgid() == 1 ? 2 : 1;  // daemon or bin
  } else {
    gid_t groups[64];
    const int n = ::getgroups(64, groups);
    for (int i = 0; i < n; ++i)
      if (groups[i] != ::getegid()) target = groups[i];
  }
  if (target == static_cast<gid_t>(-1)) {
    // Only an unprivileged user without supplementary groups gets here; root (CI) always
    // checks the group.
    ASSERT_NE(::geteuid(), 0u);
    GTEST_SKIP() << "no second group to chown to: group not checked";
  }
  const group* g = ::getgrgid(target);
  ASSERT_NE(g, nullptr);
  p.socket_group = g->gr_name;
  ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
  struct stat st {};
  ASSERT_EQ(::lstat(p.socket_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_gid, target);
  EXPECT_EQ(st.st_mode & 0777u, 0660u);
}

TEST(UnixCommandServer, StaleSocketFileIsReplaced) {
  TempDir d;
  const std::string path = d.file("fc.sock");
  {  // a crashed run: a bound socket file nobody listens on any more
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    ::close(fd);
    ASSERT_EQ(::chmod(path.c_str(), 0707), 0);  // a mode the new socket file must not inherit
  }
  ASSERT_EQ(connect_raw(path), -1);  // stale: nobody answers
  struct stat before {};
  ASSERT_EQ(::lstat(path.c_str(), &before), 0);
  ASSERT_TRUE(S_ISSOCK(before.st_mode));
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(path), h.fn(), &err)) << err;
  struct stat after {};
  ASSERT_EQ(::lstat(path.c_str(), &after), 0);
  EXPECT_TRUE(S_ISSOCK(after.st_mode));
  EXPECT_EQ(after.st_mode & 0777u, 0660u);  // a new socket file (the inode number may be reused)
  const auto r = dops::request(path, "hold", 2.0);
  ASSERT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
  EXPECT_EQ(r.reply.rfind("got: hold", 0), 0u);
}

TEST(UnixCommandServer, LiveSocketOfAnotherServerIsNotStolen) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer first, second;
  std::string err;
  ASSERT_TRUE(first.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  EXPECT_FALSE(second.start(params_for(d.file("fc.sock")), h.fn(), &err));
  EXPECT_NE(err.find("another server answers"), std::string::npos) << err;
  const auto r = dops::request(d.file("fc.sock"), "land", 2.0);  // the first still serves
  EXPECT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
}

TEST(UnixCommandServer, RegularFileAtThePathIsNotDeleted) {
  TempDir d;
  const std::string path = d.file("fc.sock");
  std::ofstream(path) << "precious\n";
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  EXPECT_FALSE(s.start(params_for(path), h.fn(), &err));
  EXPECT_NE(err.find(path + ": exists and is not a socket (a regular file); not removed"), std::string::npos) << err;
  std::ifstream in(path);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "precious");
  EXPECT_FALSE(s.running());
}

TEST(UnixCommandServer, SymlinkAtThePathIsNotFollowedOrDeleted) {
  TempDir d;
  const std::string target = d.file("target"), path = d.file("fc.sock");
  std::ofstream(target) << "x\n";
  fs::create_symlink(target, path);
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  EXPECT_FALSE(s.start(params_for(path), h.fn(), &err));
  EXPECT_NE(err.find("a symbolic link"), std::string::npos) << err;
  EXPECT_TRUE(fs::is_symlink(path));
  EXPECT_TRUE(fs::exists(target));
}

TEST(UnixCommandServer, MissingFolderAndOverlongPathAreClearErrors) {
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  EXPECT_FALSE(s.start(params_for("/tmp/omav_no_such_dir_x/fc.sock"), h.fn(), &err));
  EXPECT_NE(err.find("/tmp/omav_no_such_dir_x/fc.sock: bind(): No such file or directory (does its folder exist?)"),
            std::string::npos)
      << err;
  EXPECT_FALSE(s.start(params_for("/tmp/" + std::string(120, 'a')), h.fn(), &err));
  EXPECT_NE(err.find("expected a socket path of 1..107 bytes, got 125"), std::string::npos) << err;
}

TEST(UnixCommandServer, StopRemovesTheSocketFile) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  ASSERT_TRUE(fs::exists(d.file("fc.sock")));
  s.stop();
  EXPECT_FALSE(s.running());
  EXPECT_FALSE(fs::exists(d.file("fc.sock")));
  const auto r = dops::request(d.file("fc.sock"), "arm", 1.0);
  EXPECT_EQ(r.status, dops::RequestStatus::kConnectFailed);
  s.stop();  // idempotent
}

TEST(UnixCommandServer, StopLeavesAReplacedSocketFileAlone) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  const std::string path = d.file("fc.sock");
  ASSERT_TRUE(s.start(params_for(path), h.fn(), &err)) << err;
  ASSERT_EQ(::unlink(path.c_str()), 0);  // someone else's file now lives at the path
  std::ofstream(path) << "other\n";
  s.stop();
  EXPECT_TRUE(fs::exists(path));
}

TEST(UnixCommandServer, OverlongLineIsRefusedAndClosedWithoutReachingTheHandler) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  // 64 bytes + '\n' is the longest accepted line; 65 bytes is refused, with or without '\n'.
  const auto ok = dops::request(d.file("fc.sock"), std::string(64, 'a'), 2.0);
  ASSERT_EQ(ok.status, dops::RequestStatus::kOk) << ok.error;
  EXPECT_EQ(ok.reply.rfind("got: " + std::string(64, 'a'), 0), 0u);
  const auto bad = dops::request(d.file("fc.sock"), std::string(65, 'b'), 2.0);
  ASSERT_EQ(bad.status, dops::RequestStatus::kOk) << bad.error;
  EXPECT_EQ(bad.reply, "refused: line_too_long: a request line is at most 64 bytes before its newline\n");
  const auto huge = dops::request(d.file("fc.sock"), std::string(100000, 'c'), 2.0);
  ASSERT_EQ(huge.status, dops::RequestStatus::kOk) << huge.error;
  EXPECT_EQ(huge.reply.rfind("refused: line_too_long:", 0), 0u);
  EXPECT_EQ(h.seen().size(), 1u);
  EXPECT_EQ(s.counters().too_long.load(), 2u);
}

TEST(UnixCommandServer, ClientVanishingMidLineIsNeverExecutedAndHurtsNoOne) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  const int fd = connect_raw(d.file("fc.sock"));
  ASSERT_GE(fd, 0);
  send_raw(fd, "goto 1 2 3");  // "goto 1 2 30" cut short must never fly
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::close(fd);
  EXPECT_TRUE(eventually([&] { return s.counters().incomplete.load() == 1u; }));
  EXPECT_TRUE(h.seen().empty());
  // Half-closed after a partial line: also not executed.
  const int fd2 = connect_raw(d.file("fc.sock"));
  send_raw(fd2, "kil");
  ::shutdown(fd2, SHUT_WR);
  EXPECT_EQ(read_all(fd2), "");
  ::close(fd2);
  EXPECT_TRUE(h.seen().empty());
  const auto r = dops::request(d.file("fc.sock"), "status", 2.0);
  EXPECT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
  EXPECT_EQ(h.seen(), std::vector<std::string>{"status"});
}

TEST(UnixCommandServer, OnlyTheFirstLineOfAConnectionIsHandled) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  const int fd = connect_raw(d.file("fc.sock"));
  send_raw(fd, "arm\ntakeoff\n");
  EXPECT_EQ(read_all(fd).rfind("got: arm", 0), 0u);
  ::close(fd);
  EXPECT_EQ(h.seen(), std::vector<std::string>{"arm"});
}

TEST(UnixCommandServer, SilentClientTimesOut) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  auto p = params_for(d.file("fc.sock"));
  p.client_timeout_s = 0.2;
  std::string err;
  ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
  const int fd = connect_raw(p.socket_path);
  send_raw(fd, "ar");
  EXPECT_EQ(read_all(fd), "refused: timeout: no complete request line within 200 ms\n");
  ::close(fd);
  EXPECT_EQ(s.counters().timeouts.load(), 1u);
  EXPECT_TRUE(h.seen().empty());
}

TEST(UnixCommandServer, ConcurrentClientsAreServedUpToTheLimitAndTheRestRefused) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  auto p = params_for(d.file("fc.sock"));
  p.max_clients = 3;
  std::string err;
  ASSERT_TRUE(s.start(p, h.fn(), &err)) << err;
  // Three idle connections hold every slot ...
  std::vector<int> idle;
  for (int i = 0; i < 3; ++i) idle.push_back(connect_raw(p.socket_path));
  EXPECT_TRUE(eventually([&] { return s.counters().connections.load() == 3u; }));
  // ... so a fourth is refused at once, by name.
  const auto r = dops::request(p.socket_path, "arm", 2.0);
  ASSERT_EQ(r.status, dops::RequestStatus::kOk) << r.error;
  EXPECT_EQ(r.reply, "refused: too_many_clients: 3 clients are connected; try again\n");
  EXPECT_TRUE(h.seen().empty());
  // Each held slot still gets its own answer.
  for (std::size_t i = 0; i < idle.size(); ++i) {
    send_raw(idle[i], "hold " + std::to_string(i) + "\n");
    EXPECT_EQ(read_all(idle[i]).rfind("got: hold " + std::to_string(i), 0), 0u);
    ::close(idle[i]);
  }
  // Many clients at once from threads, more than the limit: each gets a complete reply, and
  // every accepted one reached the handler exactly once.
  constexpr int kThreads = 12;
  std::vector<std::string> replies(kThreads);
  std::vector<std::thread> ts;
  for (int i = 0; i < kThreads; ++i)
    ts.emplace_back([&, i] { replies[static_cast<std::size_t>(i)] =
                                 dops::request(p.socket_path, "land " + std::to_string(i), 3.0).reply; });
  for (auto& t : ts) t.join();
  int served = 0, refused = 0;
  for (int i = 0; i < kThreads; ++i) {
    const auto& rep = replies[static_cast<std::size_t>(i)];
    if (rep.rfind("got: land " + std::to_string(i) + " ", 0) == 0) ++served;
    else if (rep.rfind("refused: too_many_clients:", 0) == 0) ++refused;
    else ADD_FAILURE() << "client " << i << ": " << rep;
  }
  EXPECT_EQ(served + refused, kThreads);
  EXPECT_GE(served, 1);
  EXPECT_EQ(h.seen().size(), 3u + static_cast<std::size_t>(served));
}

// Review (h/rev2): with no file descriptor left, accept() fails and the connection stays
// pending, so the listening socket stays readable: the server must pause accepting, not spin
// in poll() (it did: tens of thousands of failed accepts per second on a 2-core vehicle), and
// serve the client once descriptors are free again.
TEST(UnixCommandServer, OutOfFileDescriptorsPausesAcceptingInsteadOfSpinning) {
  TempDir d;
  EchoHandler h;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &old), 0);
  const int probe = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  ASSERT_GE(probe, 0);
  ::close(probe);
  rlimit low = old;
  low.rlim_cur = static_cast<rlim_t>(probe) + 32;  // a few descriptors above those in use
  ASSERT_LE(low.rlim_cur, old.rlim_max);
  // Restores the limit and frees the fillers whatever assertion ends the test.
  struct Restore {
    rlimit old;
    std::vector<int> fill;
    ~Restore() {
      for (int f : fill) ::close(f);
      (void)::setrlimit(RLIMIT_NOFILE, &old);
    }
  } restore{old, {}};
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  for (int fd; (fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC)) >= 0;) restore.fill.push_back(fd);
  ASSERT_EQ(errno, EMFILE);
  ASSERT_FALSE(restore.fill.empty());
  ::close(restore.fill.back());  // one descriptor for the client's socket, none for accept()
  restore.fill.pop_back();
  const int fd = connect_raw(d.file("fc.sock"));
  ASSERT_GE(fd, 0);
  const auto failed_before = s.counters().accept_failed.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto failed = s.counters().accept_failed.load() - failed_before;
  for (int f : restore.fill) ::close(f);
  restore.fill.clear();
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &old), 0);
  EXPECT_GE(failed, 1u);
  EXPECT_LE(failed, 5u) << "accept() retried " << failed << " times in 300 ms";
  send_raw(fd, "arm\n");
  EXPECT_EQ(read_all(fd).rfind("got: arm", 0), 0u);
  ::close(fd);
  EXPECT_EQ(h.seen(), std::vector<std::string>{"arm"});
}

TEST(UnixCommandServer, ThreadRunsSchedOtherEvenWhenStartedFromAFifoThread) {
  TempDir d;
  std::atomic<int> policy{-1};
  dops::UnixCommandServer s;
  std::string err;
  bool started = false, fifo = false;
  // start() from a SCHED_FIFO thread: the server thread would inherit FIFO without its own
  // pthread_setschedparam(SCHED_OTHER).
  std::thread starter([&] {
    sched_param sp{};
    sp.sched_priority = 1;
    fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    if (!fifo) return;
    started = s.start(params_for(d.file("fc.sock")),
                      [&](std::string_view, const dops::PeerCredentials&) {
                        int pol = 0;
                        sched_param q{};
                        pthread_getschedparam(pthread_self(), &pol, &q);
                        policy = pol;
                        return std::string("ok");
                      },
                      &err);
  });
  starter.join();
  if (!fifo) {
    // Root (CI, the vehicle) must be able to: there the property is always checked.
    ASSERT_NE(::geteuid(), 0u) << "root was refused SCHED_FIFO";
    GTEST_SKIP() << "SCHED_FIFO not permitted here (needs CAP_SYS_NICE or RLIMIT_RTPRIO): not checked";
  }
  ASSERT_TRUE(started) << err;
  ASSERT_EQ(dops::request(d.file("fc.sock"), "x", 2.0).status, dops::RequestStatus::kOk);
  EXPECT_EQ(policy.load(), SCHED_OTHER);
}

TEST(UnixCommandClient, NoServerIsAConnectFailureAndASilentServerATimeout) {
  TempDir d;
  auto r = dops::request(d.file("none.sock"), "arm", 0.5);
  EXPECT_EQ(r.status, dops::RequestStatus::kConnectFailed);
  EXPECT_NE(r.error.find("cannot connect: No such file or directory (is omav_fc running?)"), std::string::npos)
      << r.error;
  // A handler slower than the client's deadline.
  EchoHandler h;
  h.delay_ms = 600;
  dops::UnixCommandServer s;
  std::string err;
  ASSERT_TRUE(s.start(params_for(d.file("fc.sock")), h.fn(), &err)) << err;
  const auto t0 = std::chrono::steady_clock::now();
  r = dops::request(d.file("fc.sock"), "arm", 0.2);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, dops::RequestStatus::kTimeout);
  EXPECT_LT(waited, 0.55);  // gave up at its own deadline, not at the handler's reply
}
