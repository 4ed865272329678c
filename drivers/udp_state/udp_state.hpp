#pragma once
// hal::StateInput over a loopback UDP socket (packet format: state_packet.hpp), and the
// matching sender. open()/close() configure (syscalls); read_latest() and send() are
// real-time safe: noexcept, non-blocking (MSG_DONTWAIT), no heap. read_latest() drains every
// queued datagram (recvmmsg, 8 per call into fixed buffers: one syscall per call normally) and
// keeps the newest usable one. Each datagram, in this order, is
//   1. dropped if its sender is not the configured source           (wrong_source),
//   2. dropped if it is not a well-formed packet                     (malformed),
//   3. rejected if a field is implausible (state_checks.hpp; NaN/inf included)
//                                               (implausible_position/velocity/rate/quaternion),
//   4. rejected if its stamp is in the future or too old against this machine's
//      CLOCK_MONOTONIC read once per recvmmsg batch (the kernel's receive timestamps are
//      CLOCK_REALTIME, so not used)                                  (stamp_future/stamp_too_old),
//   5. held or accepted by its sequence number (seq_tracker.hpp: a bogus jump costs no genuine
//      sample; a restart or an accepted bogus sample costs 2 with the default
//      SeqParams::confirm = 3: the 3rd genuine sample is used)       (out_of_order / resyncs).
// received = datagrams past 1 and 2 = accepted + out_of_order + rejections of 3 and 4.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/udp_state/seq_tracker.hpp"
#include "drivers/udp_state/state_checks.hpp"
#include "drivers/udp_state/state_packet.hpp"
#include "hal/clock.hpp"
#include "hal/state_input.hpp"

namespace omav::drivers::udp_state {

struct UdpStateParams {
  SourceFilter source;  // default: any sender
  PlausibilityLimits limits;
  StampLimits stamp;
  SeqParams seq;
};

/// Counters, written by the reader thread, readable from any thread (relaxed).
struct UdpStateCounters {
  std::atomic<std::uint64_t> received{0}, accepted{0}, malformed{0}, out_of_order{0}, resyncs{0},
      wrong_source{0}, implausible_position{0}, implausible_velocity{0}, implausible_rate{0},
      implausible_quaternion{0}, stamp_future{0}, stamp_too_old{0};
};

class UdpStateInput final : public hal::StateInput {
 public:
  ~UdpStateInput() override { close(); }
  /// Bind 127.0.0.1:port (port 0: pick one; see port()) with default parameters.
  bool open(std::uint16_t port, std::string* error) { return open(port, UdpStateParams{}, error); }
  bool open(std::uint16_t port, const UdpStateParams& params, std::string* error);
  /// The receive-time clock (CLOCK_MONOTONIC time base); nullptr: CLOCK_MONOTONIC itself.
  void set_clock(const hal::Clock* clock) noexcept { clock_ = clock; }
  void close() noexcept;
  bool read_latest(hal::StateMeasurement& out) noexcept override;
  std::uint16_t port() const noexcept { return port_; }
  const UdpStateCounters& counters() const noexcept { return c_; }
  std::uint64_t received() const noexcept { return c_.received.load(std::memory_order_relaxed); }
  std::uint64_t malformed() const noexcept { return c_.malformed.load(std::memory_order_relaxed); }
  std::uint64_t out_of_order() const noexcept { return c_.out_of_order.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kBatch = 8;  // datagrams per recvmmsg
  std::int64_t now_ns() const noexcept;
  void take(const std::uint8_t* p, std::size_t n, std::int64_t now) noexcept;
  int fd_{-1};
  std::uint16_t port_{0};
  UdpStateParams p_;
  const hal::Clock* clock_{nullptr};
  SeqTracker seq_;
  std::array<std::array<std::uint8_t, kStatePacketBytes + 1>, kBatch> rx_buf_{};
  bool have_{false};
  hal::StateMeasurement latest_;
  UdpStateCounters c_;
};

class UdpStateSender {
 public:
  ~UdpStateSender() { close(); }
  bool open(std::uint16_t port, std::string* error);  // to 127.0.0.1:port
  void close() noexcept;
  bool send(const hal::StateMeasurement& m) noexcept;
  std::uint64_t errors() const noexcept { return errors_; }

 private:
  int fd_{-1};
  std::uint64_t errors_{0};
};

}  // namespace omav::drivers::udp_state
