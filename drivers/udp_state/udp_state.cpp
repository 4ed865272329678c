#include "drivers/udp_state/udp_state.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstring>

#include "drivers/udp_state/state_packet.hpp"

namespace omav::drivers::udp_state {

namespace {
sockaddr_in loopback(std::uint16_t port) noexcept {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}
bool fail(std::string* e, const char* what, int fd) {
  if (e != nullptr) *e = std::string("UDP state: ") + what + ": " + std::strerror(errno);
  if (fd >= 0) ::close(fd);
  return false;
}
}  // namespace

bool UdpStateInput::open(std::uint16_t port, const UdpStateParams& params, std::string* error) {
  close();
  if (params.seq.confirm < 2 || params.seq.window < 1) {
    if (error != nullptr) *error = "UDP state: seq.confirm must be >= 2 and seq.window >= 1";
    return false;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(error, "socket", -1);
  sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) return fail(error, "bind 127.0.0.1", fd);
  socklen_t len = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) < 0) return fail(error, "getsockname", fd);
  port_ = ntohs(a.sin_port);
  fd_ = fd;
  p_ = params;
  seq_ = SeqTracker(params.seq);
  have_ = false;
  return true;
}

void UdpStateInput::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::int64_t UdpStateInput::now_ns() const noexcept {
  if (clock_ != nullptr) return clock_->now_ns();
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

// Steps 2-5 of the header for one datagram from an allowed source.
void UdpStateInput::take(const std::uint8_t* p, std::size_t n, std::int64_t now) noexcept {
  hal::StateMeasurement m;
  if (!decode_state_fields(p, n, m)) {
    c_.malformed.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  c_.received.fetch_add(1, std::memory_order_relaxed);
  switch (check_plausible(m.x, p_.limits)) {
    case Implausible::kNone: break;
    case Implausible::kPosition: c_.implausible_position.fetch_add(1, std::memory_order_relaxed); return;
    case Implausible::kVelocity: c_.implausible_velocity.fetch_add(1, std::memory_order_relaxed); return;
    case Implausible::kRate: c_.implausible_rate.fetch_add(1, std::memory_order_relaxed); return;
    case Implausible::kQuaternion: c_.implausible_quaternion.fetch_add(1, std::memory_order_relaxed); return;
  }
  switch (check_stamp(m.stamp_ns, now, p_.stamp)) {
    case StampVerdict::kOk: break;
    case StampVerdict::kFuture: c_.stamp_future.fetch_add(1, std::memory_order_relaxed); return;
    case StampVerdict::kTooOld: c_.stamp_too_old.fetch_add(1, std::memory_order_relaxed); return;
  }
  const bool expired = have_ && check_stamp(latest_.stamp_ns, now, p_.stamp) == StampVerdict::kTooOld;
  switch (seq_.offer(m.seq, expired)) {
    case SeqTracker::Verdict::kHold: c_.out_of_order.fetch_add(1, std::memory_order_relaxed); return;
    case SeqTracker::Verdict::kResync: c_.resyncs.fetch_add(1, std::memory_order_relaxed); break;
    case SeqTracker::Verdict::kAccept: break;
  }
  c_.accepted.fetch_add(1, std::memory_order_relaxed);
  latest_ = m;
  have_ = true;
}

bool UdpStateInput::read_latest(hal::StateMeasurement& out) noexcept {
  if (fd_ >= 0) {
    // Drain with recvmmsg, kBatch datagrams per call: one syscall per tick normally (each is a
    // host round trip under User-Mode Linux); another call only after a full batch.
    for (int round = 0; round < 64; ++round) {
      mmsghdr msgs[kBatch];
      iovec iov[kBatch];
      sockaddr_in from[kBatch];
      for (std::size_t i = 0; i < kBatch; ++i) {
        iov[i] = iovec{rx_buf_[i].data(), rx_buf_[i].size()};
        msgs[i] = mmsghdr{};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
        msgs[i].msg_hdr.msg_name = &from[i];
        msgs[i].msg_hdr.msg_namelen = sizeof from[i];
      }
      const int r = ::recvmmsg(fd_, msgs, static_cast<unsigned>(kBatch), MSG_DONTWAIT, nullptr);
      if (r <= 0) break;  // EAGAIN: drained
      const std::int64_t now = now_ns();  // one clock read per batch (a syscall under UML)
      for (int i = 0; i < r; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (!source_allowed(p_.source, ntohl(from[k].sin_addr.s_addr), ntohs(from[k].sin_port))) {
          c_.wrong_source.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        // A datagram longer than a packet is truncated into the buffer (MSG_TRUNC): malformed.
        if ((msgs[k].msg_hdr.msg_flags & MSG_TRUNC) != 0) {
          c_.malformed.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        take(rx_buf_[k].data(), static_cast<std::size_t>(msgs[k].msg_len), now);
      }
      if (static_cast<std::size_t>(r) < kBatch) break;
    }
  }
  if (!have_) return false;
  out = latest_;
  return true;
}

bool UdpStateSender::open(std::uint16_t port, std::string* error) {
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(error, "socket", -1);
  sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) return fail(error, "connect", fd);
  fd_ = fd;
  return true;
}

void UdpStateSender::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpStateSender::send(const hal::StateMeasurement& m) noexcept {
  std::uint8_t buf[kStatePacketBytes];
  encode_state(m, buf);
  const ssize_t n = ::send(fd_, buf, sizeof buf, MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(sizeof buf)) {
    ++errors_;
    return false;
  }
  return true;
}

}  // namespace omav::drivers::udp_state
