#pragma once
// Linux SocketCAN raw socket (AF_CAN, SOCK_RAW, CAN_RAW) for 29-bit DroneCAN frames.
//  - Non-blocking: every call returns at once (MSG_DONTWAIT / O_NONBLOCK).
//  - Receive filters: only the listed message data type ids (any source node) pass the
//    kernel filter; an empty list receives everything (the bus tool).
//  - Error frames enabled (CAN_RAW_ERR_FILTER = all) and counted by class, never returned.
//  - Kernel receive timestamps (SO_TIMESTAMPNS), converted to CLOCK_MONOTONIC so they share
//    the hal::Clock base; kernel receive-queue drops are counted from SO_RXQ_OVFL.
//  - Bounded transmit: a small SO_SNDBUF caps the frames queued in the kernel; when the queue
//    is full (EAGAIN/ENOBUFS) the frame is DROPPED (drop-newest) and counted — the caller's
//    next cycle supersedes it; nothing ever waits.
//  - Interface down/up: ENETDOWN/ENODEV from send/recv, or the link flags polled by
//    service(), mark the link down; service() reopens the socket (new ifindex if the
//    interface was recreated) once the link is up again, and counts both events. After a
//    link-down, sends stay off until that reopen (received traffic alone does not re-enable
//    them), so the reopen never closes a socket that a sender is using.
//  - Batched I/O (each syscall is a host round trip under User-Mode Linux, ~90-500 µs):
//    try_send_batch() hands a tick's frames to the kernel with sendmmsg (one call for up to
//    kMaxBatch frames), try_receive_batch() takes up to kMaxBatch frames with recvmmsg (the
//    timestamp and overflow control messages per frame), the clock read once per batch.
// open()/close()/service() make syscalls and may allocate (not for the 200 Hz thread;
// service() is cheap and non-blocking but belongs to the receive thread). try_send(),
// try_send_batch(), try_receive() and try_receive_batch() are real-time safe: noexcept,
// non-blocking, no heap (fixed arrays). The receive calls are for one thread only.
#include <array>
#include <linux/can.h>
#include <sys/socket.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/dronecan/can_frame.hpp"

namespace omav::drivers::socketcan {

struct SocketCanConfig {
  std::string iface{"vcan0"};
  static constexpr std::size_t kMaxFilters = 16;
  std::array<std::uint16_t, kMaxFilters> accept_type_ids{};  // message data type ids
  std::size_t n_accept{0};                                   // 0: accept all frames
  int sndbuf_bytes{4096};   // kernel tx budget; the kernel doubles it, min ~2 KiB
  int rcvbuf_bytes{65536};
  bool receive_own{false};  // CAN_RAW_RECV_OWN_MSGS (tests)
};

struct SocketCanCounters {
  std::atomic<std::uint64_t> tx_frames{0};
  std::atomic<std::uint64_t> tx_dropped_full{0};   // EAGAIN / ENOBUFS: queue full, dropped
  std::atomic<std::uint64_t> tx_dropped_down{0};   // link down / socket closed
  std::atomic<std::uint64_t> tx_errors{0};         // any other send error
  std::atomic<std::uint64_t> rx_frames{0};
  std::atomic<std::uint64_t> rx_non_extended{0};   // 11-bit or RTR frames, discarded
  std::atomic<std::uint64_t> rx_errors{0};
  std::atomic<std::uint64_t> rx_kernel_drops{0};   // SO_RXQ_OVFL: socket queue overflowed
  std::atomic<std::uint64_t> error_frames{0};
  std::atomic<std::uint64_t> bus_off{0};
  std::atomic<std::uint64_t> controller_errors{0}; // CAN_ERR_CRTL (warning/passive/overflow)
  std::atomic<std::uint64_t> link_down_events{0};
  std::atomic<std::uint64_t> reopens{0};
};

enum class TxResult : std::uint8_t { kSent = 0, kQueueFull, kLinkDown, kError };

class SocketCan {
 public:
  SocketCan() = default;
  ~SocketCan();
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Open and bind; false with a message in *error (interface missing, no AF_CAN, ...).
  bool open(const SocketCanConfig& cfg, std::string* error);
  void close() noexcept;

  static constexpr std::size_t kMaxBatch = 64;  // frames per sendmmsg / recvmmsg call

  /// Queue one frame. Real-time safe: noexcept, never blocks, no heap.
  TxResult try_send(const dronecan::CanFrame& f) noexcept;
  /// Queue frames[0, n) in order with as few sendmmsg calls as possible (one for n ≤
  /// kMaxBatch). Same drop-newest policy as try_send(): at the first frame the kernel refuses
  /// (queue full, link down, other error) the batch stops; that frame AND every later one are
  /// dropped and each is counted by the refusal's class (tx_dropped_full / tx_dropped_down /
  /// tx_errors), so every frame offered lands in exactly one counter. Returns the number of
  /// frames queued (a prefix of the batch); *first_refusal (optional) gets kSent when all went
  /// out, else the result of the first refused frame. Real-time safe: noexcept, no heap.
  std::size_t try_send_batch(const dronecan::CanFrame* frames, std::size_t n, TxResult* first_refusal) noexcept;
  /// Take one received data frame (error frames are counted and skipped). Real-time safe.
  bool try_receive(dronecan::CanFrame& out) noexcept;
  /// Take up to max (≤ kMaxBatch) received data frames with one recvmmsg call (a few more only
  /// when a whole batch held nothing but error / non-extended frames, which are counted and
  /// skipped). Kernel timestamps on CLOCK_MONOTONIC, kernel drops counted as in try_receive().
  /// Returns the number of frames written to out; 0 when nothing is queued. Real-time safe.
  std::size_t try_receive_batch(dronecan::CanFrame* out, std::size_t max) noexcept;
  /// Wait up to timeout_ms for something to read (poll). For the receive thread only.
  bool wait_readable(int timeout_ms) noexcept;
  /// Detect link down/up and reopen when needed. Receive thread; non-blocking.
  void service() noexcept;

  bool link_up() const noexcept { return link_up_.load(std::memory_order_relaxed); }
  bool is_open() const noexcept { return fd_.load(std::memory_order_relaxed) >= 0; }
  const SocketCanCounters& counters() const noexcept { return counters_; }
  const SocketCanConfig& config() const noexcept { return cfg_; }

 private:
  int open_socket(std::string* error) noexcept;
  bool iface_up(int* ifindex) const noexcept;
  void mark_down() noexcept;
  void count_error_frame(const dronecan::CanFrame& f, std::uint32_t raw_id) noexcept;
  TxResult classify_send_error(int err) noexcept;
  /// One received can_frame + its control messages → out (false: counted and skipped).
  bool accept_frame(const can_frame& cf, const msghdr& msg, std::int64_t& mono_now_ns, dronecan::CanFrame& out) noexcept;
  void refresh_offset(std::int64_t mono_now_ns) noexcept;

  SocketCanConfig cfg_;
  std::atomic<int> fd_{-1};
  std::atomic<bool> link_up_{false};
  std::atomic<bool> reopen_pending_{false};  // set when the link went down; cleared by a reopen
  int ifindex_{0};
  SocketCanCounters counters_;
  std::uint32_t last_ovfl_{0};
  std::int64_t rt_minus_mono_ns_{0};  // CLOCK_REALTIME − CLOCK_MONOTONIC (receive thread only)
  std::int64_t offset_at_ns_{0};
  std::int64_t first_width_ns_{0};
  int ctl_fd_{-1};  // for the link-flag ioctls of service()
  // recvmmsg buffers (receive thread only).
  static constexpr std::size_t kCtrlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));
  struct RxSlot {
    can_frame cf;
    iovec iov;
    alignas(cmsghdr) char ctrl[kCtrlBytes];
  };
  std::array<RxSlot, kMaxBatch> rx_slots_{};
  std::array<mmsghdr, kMaxBatch> rx_msgs_{};
};

}  // namespace omav::drivers::socketcan
