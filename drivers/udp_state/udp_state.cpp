#include "drivers/udp_state/udp_state.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>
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

bool UdpStateInput::open(std::uint16_t port, std::string* error) {
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(error, "socket", -1);
  sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) return fail(error, "bind 127.0.0.1", fd);
  socklen_t len = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) < 0) return fail(error, "getsockname", fd);
  port_ = ntohs(a.sin_port);
  fd_ = fd;
  return true;
}

void UdpStateInput::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpStateInput::read_latest(hal::StateMeasurement& out) noexcept {
  if (fd_ >= 0) {
    // Drain with recvmmsg, kBatch datagrams per call: one syscall per tick normally (each is a
    // host round trip under User-Mode Linux); another call only after a full batch.
    for (int round = 0; round < 64; ++round) {
      mmsghdr msgs[kBatch];
      iovec iov[kBatch];
      for (std::size_t i = 0; i < kBatch; ++i) {
        iov[i] = iovec{rx_buf_[i].data(), rx_buf_[i].size()};
        msgs[i] = mmsghdr{};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      const int r = ::recvmmsg(fd_, msgs, static_cast<unsigned>(kBatch), MSG_DONTWAIT, nullptr);
      if (r <= 0) break;  // EAGAIN: drained
      for (int i = 0; i < r; ++i) {
        const auto k = static_cast<std::size_t>(i);
        hal::StateMeasurement m;
        // A datagram longer than a packet is truncated into the buffer (MSG_TRUNC): malformed.
        if ((msgs[k].msg_hdr.msg_flags & MSG_TRUNC) != 0 ||
            !decode_state(rx_buf_[k].data(), static_cast<std::size_t>(msgs[k].msg_len), m)) {
          malformed_.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        received_.fetch_add(1, std::memory_order_relaxed);
        if (have_ && static_cast<std::int32_t>(m.seq - latest_.seq) <= 0) {
          stale_.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        latest_ = m;
        have_ = true;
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
