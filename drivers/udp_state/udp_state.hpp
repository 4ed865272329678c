#pragma once
// hal::StateInput over a loopback UDP socket (packet format: state_packet.hpp), and the
// matching sender. open()/close() configure (syscalls); read_latest() and send() are
// real-time safe: noexcept, non-blocking (MSG_DONTWAIT), no heap. read_latest() drains every
// queued datagram (recvmmsg, 8 per call into fixed buffers: one syscall per call normally) and
// keeps the newest well-formed one (by seq); malformed datagrams and samples older than the
// newest are counted and dropped.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/udp_state/state_packet.hpp"
#include "hal/state_input.hpp"

namespace omav::drivers::udp_state {

class UdpStateInput final : public hal::StateInput {
 public:
  ~UdpStateInput() override { close(); }
  /// Bind 127.0.0.1:port (port 0: pick one; see port()).
  bool open(std::uint16_t port, std::string* error);
  void close() noexcept;
  bool read_latest(hal::StateMeasurement& out) noexcept override;
  std::uint16_t port() const noexcept { return port_; }
  std::uint64_t received() const noexcept { return received_.load(std::memory_order_relaxed); }
  std::uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }
  std::uint64_t out_of_order() const noexcept { return stale_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kBatch = 8;  // datagrams per recvmmsg
  int fd_{-1};
  std::uint16_t port_{0};
  std::array<std::array<std::uint8_t, kStatePacketBytes + 1>, kBatch> rx_buf_{};
  bool have_{false};
  hal::StateMeasurement latest_;
  std::atomic<std::uint64_t> received_{0}, malformed_{0}, stale_{0};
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
