#include "drivers/socketcan/socketcan.hpp"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>

namespace omav::drivers::socketcan {

namespace {
std::int64_t clock_ns(clockid_t c) noexcept {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

SocketCan::~SocketCan() { close(); }

bool SocketCan::open(const SocketCanConfig& cfg, std::string* error) {
  close();
  cfg_ = cfg;
  const int fd = open_socket(error);
  if (fd < 0) return false;
  fd_.store(fd);
  link_up_.store(iface_up(nullptr));
  return true;
}

int SocketCan::open_socket(std::string* error) noexcept {
  auto fail = [&](const char* what, int fd) {
    if (error != nullptr) *error = cfg_.iface + ": " + what + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return -1;
  };
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)", -1);
  if (cfg_.iface.size() >= IFNAMSIZ) {
    errno = ENAMETOOLONG;
    return fail("interface name", fd);
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, cfg_.iface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("no such CAN interface (SIOCGIFINDEX)", fd);
  ifindex_ = ifr.ifr_ifindex;

  // Kernel filters: message frames (extended, service bit 0) of the listed data types.
  can_filter filters[SocketCanConfig::kMaxFilters];
  const std::size_t n = cfg_.n_accept > SocketCanConfig::kMaxFilters ? SocketCanConfig::kMaxFilters : cfg_.n_accept;
  for (std::size_t i = 0; i < n; ++i) {
    filters[i].can_id = (static_cast<canid_t>(cfg_.accept_type_ids[i]) << 8) | CAN_EFF_FLAG;
    filters[i].can_mask = (0xFFFFu << 8) | 0x80u | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (n > 0 && ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                            static_cast<socklen_t>(n * sizeof(can_filter))) < 0)
    return fail("CAN_RAW_FILTER", fd);
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
    return fail("CAN_RAW_ERR_FILTER", fd);
  const int own = cfg_.receive_own ? 1 : 0;
  (void)::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own);
  const int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) < 0) return fail("SO_TIMESTAMPNS", fd);
  (void)::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  if (cfg_.sndbuf_bytes > 0) (void)::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &cfg_.sndbuf_bytes, sizeof(int));
  if (cfg_.rcvbuf_bytes > 0) {
    // SO_RCVBUF is capped by net.core.rmem_max; with CAP_NET_ADMIN, force the full size.
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &cfg_.rcvbuf_bytes, sizeof(int)) < 0)
      (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &cfg_.rcvbuf_bytes, sizeof(int));
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex_;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind", fd);
  last_ovfl_ = 0;
  return fd;
}

void SocketCan::close() noexcept {
  const int fd = fd_.exchange(-1);
  if (fd >= 0) ::close(fd);
  link_up_.store(false);
}

void SocketCan::mark_down() noexcept {
  if (link_up_.exchange(false)) counters_.link_down_events.fetch_add(1, std::memory_order_relaxed);
}

TxResult SocketCan::try_send(const dronecan::CanFrame& f) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0 || !link_up_.load(std::memory_order_relaxed)) {
    counters_.tx_dropped_down.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kLinkDown;
  }
  can_frame cf{};
  cf.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  cf.can_dlc = f.dlc > 8 ? 8 : f.dlc;
  std::memcpy(cf.data, f.data.data(), cf.can_dlc);
  const ssize_t r = ::send(fd, &cf, sizeof cf, MSG_DONTWAIT);
  if (r == static_cast<ssize_t>(sizeof cf)) {
    counters_.tx_frames.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kSent;
  }
  if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    counters_.tx_dropped_full.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kQueueFull;
  }
  if (r < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) {
    mark_down();
    counters_.tx_dropped_down.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kLinkDown;
  }
  counters_.tx_errors.fetch_add(1, std::memory_order_relaxed);
  return TxResult::kError;
}

void SocketCan::count_error_frame(const dronecan::CanFrame& f, std::uint32_t raw_id) noexcept {
  counters_.error_frames.fetch_add(1, std::memory_order_relaxed);
  if ((raw_id & CAN_ERR_BUSOFF) != 0) counters_.bus_off.fetch_add(1, std::memory_order_relaxed);
  if ((raw_id & CAN_ERR_CRTL) != 0) counters_.controller_errors.fetch_add(1, std::memory_order_relaxed);
  (void)f;
}

bool SocketCan::try_receive(dronecan::CanFrame& out) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0) return false;
  for (;;) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char ctrl[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    const ssize_t r = ::recvmsg(fd, &msg, MSG_DONTWAIT);
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
      if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO) mark_down();
      else counters_.rx_errors.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (r != static_cast<ssize_t>(sizeof cf)) {
      counters_.rx_errors.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    std::int64_t stamp_rt = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp_rt = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t ovfl;
        std::memcpy(&ovfl, CMSG_DATA(c), sizeof ovfl);
        if (ovfl != last_ovfl_) counters_.rx_kernel_drops.fetch_add(ovfl - last_ovfl_, std::memory_order_relaxed);
        last_ovfl_ = ovfl;
      }
    }
    if (!link_up_.load(std::memory_order_relaxed)) link_up_.store(true);  // traffic: it's up
    dronecan::CanFrame f;
    f.dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
    std::memcpy(f.data.data(), cf.data, f.dlc);
    if ((cf.can_id & CAN_ERR_FLAG) != 0) {
      count_error_frame(f, cf.can_id);
      continue;
    }
    if ((cf.can_id & CAN_EFF_FLAG) == 0 || (cf.can_id & CAN_RTR_FLAG) != 0) {
      counters_.rx_non_extended.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    f.id = cf.can_id & CAN_EFF_MASK;
    // Kernel time is CLOCK_REALTIME; shift it onto CLOCK_MONOTONIC (hal::Clock base) with an
    // offset measured between two REALTIME reads and refreshed every 100 ms (cheap per frame;
    // a sample whose bracket is wider than 50 µs, i.e. preempted, is not used).
    const std::int64_t mono = clock_ns(CLOCK_MONOTONIC);
    if (offset_at_ns_ == 0 || mono - offset_at_ns_ > 100'000'000) {
      // Narrowest of three brackets (the first measurement must be usable even if preempted).
      std::int64_t best_width = INT64_MAX, best_offset = 0, at = mono;
      for (int i = 0; i < (offset_at_ns_ == 0 ? 3 : 1); ++i) {
        const std::int64_t r1 = clock_ns(CLOCK_REALTIME);
        const std::int64_t m = clock_ns(CLOCK_MONOTONIC);
        const std::int64_t r2 = clock_ns(CLOCK_REALTIME);
        if (r2 - r1 < best_width) {
          best_width = r2 - r1;
          best_offset = (r1 + (r2 - r1) / 2) - m;
          at = m;
        }
      }
      if (offset_at_ns_ == 0 || best_width < 50'000) {
        rt_minus_mono_ns_ = best_offset;
        offset_at_ns_ = at;
      }
    }
    f.stamp_ns = stamp_rt != 0 ? stamp_rt - rt_minus_mono_ns_ : mono;
    counters_.rx_frames.fetch_add(1, std::memory_order_relaxed);
    out = f;
    return true;
  }
}

bool SocketCan::wait_readable(int timeout_ms) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0) {
    if (timeout_ms > 0) {
      timespec ts{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1'000'000};
      nanosleep(&ts, nullptr);
    }
    return false;
  }
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r > 0 && (p.revents & POLLERR) != 0) return true;  // recv will report the error
  return r > 0 && (p.revents & POLLIN) != 0;
}

bool SocketCan::iface_up(int* ifindex) const noexcept {
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, cfg_.iface.c_str(), IFNAMSIZ - 1);
  bool up = false;
  if (::ioctl(s, SIOCGIFINDEX, &ifr) == 0) {
    if (ifindex != nullptr) *ifindex = ifr.ifr_ifindex;
    if (::ioctl(s, SIOCGIFFLAGS, &ifr) == 0) up = (ifr.ifr_flags & IFF_UP) != 0;
  }
  ::close(s);
  return up;
}

void SocketCan::service() noexcept {
  int idx = 0;
  const bool up = iface_up(&idx);
  if (!up) {
    mark_down();
    return;
  }
  if (fd_.load() >= 0 && idx == ifindex_ && link_up_.load()) return;
  // Came back (or was recreated): reopen so filters and binding are fresh.
  const int old = fd_.exchange(-1);
  if (old >= 0) ::close(old);
  const int fd = open_socket(nullptr);
  if (fd < 0) return;
  fd_.store(fd);
  link_up_.store(true);
  counters_.reopens.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace omav::drivers::socketcan
