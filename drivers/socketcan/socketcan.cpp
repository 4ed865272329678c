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
  reopen_pending_.store(false);
  if (ctl_fd_ < 0) ctl_fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);  // unbound: ioctls only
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
  if (ctl_fd_ >= 0) ::close(ctl_fd_);
  ctl_fd_ = -1;
  link_up_.store(false);
}

void SocketCan::mark_down() noexcept {
  reopen_pending_.store(true, std::memory_order_relaxed);
  if (link_up_.exchange(false)) counters_.link_down_events.fetch_add(1, std::memory_order_relaxed);
}

TxResult SocketCan::classify_send_error(int err) noexcept {
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) return TxResult::kQueueFull;
  if (err == ENETDOWN || err == ENODEV || err == ENXIO) {
    mark_down();
    return TxResult::kLinkDown;
  }
  return TxResult::kError;
}

namespace {
void count_refused(SocketCanCounters& c, TxResult r, std::uint64_t n) noexcept {
  if (n == 0) return;
  switch (r) {
    case TxResult::kQueueFull: c.tx_dropped_full.fetch_add(n, std::memory_order_relaxed); break;
    case TxResult::kLinkDown: c.tx_dropped_down.fetch_add(n, std::memory_order_relaxed); break;
    default: c.tx_errors.fetch_add(n, std::memory_order_relaxed); break;
  }
}

void to_kernel(const dronecan::CanFrame& f, can_frame& cf) noexcept {
  cf = can_frame{};
  cf.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  cf.can_dlc = f.dlc > 8 ? 8 : f.dlc;
  std::memcpy(cf.data, f.data.data(), cf.can_dlc);
}
}  // namespace

TxResult SocketCan::try_send(const dronecan::CanFrame& f) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0 || !link_up_.load(std::memory_order_relaxed)) {
    counters_.tx_dropped_down.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kLinkDown;
  }
  can_frame cf;
  to_kernel(f, cf);
  const ssize_t r = ::send(fd, &cf, sizeof cf, MSG_DONTWAIT);
  if (r == static_cast<ssize_t>(sizeof cf)) {
    counters_.tx_frames.fetch_add(1, std::memory_order_relaxed);
    return TxResult::kSent;
  }
  const TxResult res = r < 0 ? classify_send_error(errno) : TxResult::kError;
  count_refused(counters_, res, 1);
  return res;
}

std::size_t SocketCan::try_send_batch(const dronecan::CanFrame* frames, std::size_t n,
                                      TxResult* first_refusal) noexcept {
  if (first_refusal != nullptr) *first_refusal = TxResult::kSent;
  if (n == 0) return 0;
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0 || !link_up_.load(std::memory_order_relaxed)) {
    count_refused(counters_, TxResult::kLinkDown, n);
    if (first_refusal != nullptr) *first_refusal = TxResult::kLinkDown;
    return 0;
  }
  can_frame cf[kMaxBatch];
  iovec iov[kMaxBatch];
  mmsghdr msgs[kMaxBatch];
  std::size_t sent = 0;
  // A partial sendmmsg (the kernel refused frame k after queuing k−1 of them) loses the
  // error code; the next call starts at the refused frame and reports it (or sends it, if the
  // queue drained meanwhile). At most n + 1 calls in the worst case, one per chunk normally.
  while (sent < n) {
    const std::size_t chunk = (n - sent) < kMaxBatch ? (n - sent) : kMaxBatch;
    for (std::size_t i = 0; i < chunk; ++i) {
      to_kernel(frames[sent + i], cf[i]);
      iov[i] = iovec{&cf[i], sizeof(can_frame)};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int r = ::sendmmsg(fd, msgs, static_cast<unsigned>(chunk), MSG_DONTWAIT);
    if (r > 0) {
      sent += static_cast<std::size_t>(r);
      counters_.tx_frames.fetch_add(static_cast<std::uint64_t>(r), std::memory_order_relaxed);
      continue;
    }
    const TxResult res = r < 0 ? classify_send_error(errno) : TxResult::kError;
    count_refused(counters_, res, n - sent);  // drop-newest: this frame and every later one
    if (first_refusal != nullptr) *first_refusal = res;
    return sent;
  }
  return sent;
}

void SocketCan::count_error_frame(const dronecan::CanFrame& f, std::uint32_t raw_id) noexcept {
  counters_.error_frames.fetch_add(1, std::memory_order_relaxed);
  if ((raw_id & CAN_ERR_BUSOFF) != 0) counters_.bus_off.fetch_add(1, std::memory_order_relaxed);
  if ((raw_id & CAN_ERR_CRTL) != 0) counters_.controller_errors.fetch_add(1, std::memory_order_relaxed);
  (void)f;
}

void SocketCan::refresh_offset(std::int64_t mono) noexcept {
  // Narrowest of three brackets (the first measurement must be usable even if preempted);
  // a later sample whose bracket is wider than 50 µs and than 1.5x the first one (preempted;
  // under UML one clock read alone takes ~90 µs) is not used, and retried 100 ms later.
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
  if (offset_at_ns_ == 0) first_width_ns_ = best_width;
  if (offset_at_ns_ == 0 || best_width < 50'000 || 2 * best_width < 3 * first_width_ns_) {
    rt_minus_mono_ns_ = best_offset;
    offset_at_ns_ = at;
  } else {
    offset_at_ns_ = mono;  // try again in 100 ms
  }
}

bool SocketCan::accept_frame(const can_frame& cf, const msghdr& msg, std::int64_t& mono_now,
                             dronecan::CanFrame& out) noexcept {
  std::int64_t stamp_rt = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(const_cast<msghdr*>(&msg), c)) {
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
  // Traffic: the link is up — unless it went down and service() has yet to reopen the socket
  // (sends stay off until then, so the reopen never closes a socket a sender is using).
  if (!link_up_.load(std::memory_order_relaxed) && !reopen_pending_.load(std::memory_order_relaxed))
    link_up_.store(true);
  dronecan::CanFrame f;
  f.dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
  std::memcpy(f.data.data(), cf.data, f.dlc);
  if ((cf.can_id & CAN_ERR_FLAG) != 0) {
    count_error_frame(f, cf.can_id);
    return false;
  }
  if ((cf.can_id & CAN_EFF_FLAG) == 0 || (cf.can_id & CAN_RTR_FLAG) != 0) {
    counters_.rx_non_extended.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  f.id = cf.can_id & CAN_EFF_MASK;
  // Kernel time is CLOCK_REALTIME; shift it onto CLOCK_MONOTONIC (hal::Clock base) with an
  // offset measured between two REALTIME reads and refreshed every 100 ms of frame time. The
  // monotonic clock is read only for that refresh or a frame without a kernel stamp
  // (mono_now < 0: not read yet; read at most once per batch), so a stamped frame costs no
  // clock syscall.
  if (stamp_rt != 0) {
    const std::int64_t approx_mono = stamp_rt - rt_minus_mono_ns_;
    if (offset_at_ns_ == 0 || approx_mono - offset_at_ns_ > 100'000'000) {
      if (mono_now < 0) mono_now = clock_ns(CLOCK_MONOTONIC);
      refresh_offset(mono_now);
    }
    f.stamp_ns = stamp_rt - rt_minus_mono_ns_;
  } else {
    if (mono_now < 0) mono_now = clock_ns(CLOCK_MONOTONIC);
    f.stamp_ns = mono_now;
  }
  counters_.rx_frames.fetch_add(1, std::memory_order_relaxed);
  out = f;
  return true;
}

bool SocketCan::try_receive(dronecan::CanFrame& out) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0) return false;
  for (;;) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char ctrl[kCtrlBytes];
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
    std::int64_t mono = -1;
    if (accept_frame(cf, msg, mono, out)) return true;
  }
}

std::size_t SocketCan::try_receive_batch(dronecan::CanFrame* out, std::size_t max) noexcept {
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0 || max == 0) return 0;
  if (max > kMaxBatch) max = kMaxBatch;
  std::size_t got = 0;
  // Bounded: a full batch of nothing but error / non-extended frames is followed by at most
  // three more calls (a flood of them cannot keep this thread here).
  for (int round = 0; round < 4 && got == 0; ++round) {
    for (std::size_t i = 0; i < max; ++i) {
      RxSlot& s = rx_slots_[i];
      s.iov = iovec{&s.cf, sizeof(can_frame)};
      mmsghdr& m = rx_msgs_[i];
      m = mmsghdr{};
      m.msg_hdr.msg_iov = &s.iov;
      m.msg_hdr.msg_iovlen = 1;
      m.msg_hdr.msg_control = s.ctrl;
      m.msg_hdr.msg_controllen = sizeof s.ctrl;
    }
    const int r = ::recvmmsg(fd, rx_msgs_.data(), static_cast<unsigned>(max), MSG_DONTWAIT, nullptr);
    if (r <= 0) {
      if (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
        if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO) mark_down();
        else counters_.rx_errors.fetch_add(1, std::memory_order_relaxed);
      }
      return got;
    }
    std::int64_t mono = -1;
    for (int i = 0; i < r; ++i) {
      const mmsghdr& m = rx_msgs_[static_cast<std::size_t>(i)];
      if (m.msg_len != sizeof(can_frame)) {
        counters_.rx_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const RxSlot& s = rx_slots_[static_cast<std::size_t>(i)];
      if (accept_frame(s.cf, m.msg_hdr, mono, out[got])) ++got;
    }
    if (static_cast<std::size_t>(r) < max) break;  // the queue is drained
  }
  return got;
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
  // The long-lived unbound control socket: two ioctls per check (a temporary one if missing).
  const int s = ctl_fd_ >= 0 ? ctl_fd_ : ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, cfg_.iface.c_str(), IFNAMSIZ - 1);
  bool up = false;
  if (::ioctl(s, SIOCGIFINDEX, &ifr) == 0) {
    if (ifindex != nullptr) *ifindex = ifr.ifr_ifindex;
    if (::ioctl(s, SIOCGIFFLAGS, &ifr) == 0) up = (ifr.ifr_flags & IFF_UP) != 0;
  }
  if (s != ctl_fd_) ::close(s);
  return up;
}

void SocketCan::service() noexcept {
  int idx = 0;
  const bool up = iface_up(&idx);
  if (!up) {
    mark_down();
    return;
  }
  if (fd_.load() >= 0 && idx == ifindex_ && link_up_.load() && !reopen_pending_.load()) return;
  // Came back (or was recreated): reopen so filters and binding are fresh.
  const int old = fd_.exchange(-1);
  if (old >= 0) ::close(old);
  const int fd = open_socket(nullptr);
  if (fd < 0) return;
  fd_.store(fd);
  reopen_pending_.store(false);
  link_up_.store(true);
  counters_.reopens.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace omav::drivers::socketcan
