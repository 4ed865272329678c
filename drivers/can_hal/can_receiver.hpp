#pragma once
// The CAN receive thread: waits on the socket (poll, 10 ms), reassembles DroneCAN transfers,
// feeds esc/actuator status to ActuatorTelemetry and services the link (down/up recovery).
// It may run SCHED_FIFO at a priority at or above the 200 Hz sender's (needed under UML,
// where a lower-priority receiver starves and frames are lost). start()/stop() are not
// real-time; the loop itself never allocates.
#include <atomic>
#include <cstdint>
#include <thread>

#include "drivers/can_hal/actuator_telemetry.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace omav::drivers::can_hal {

class CanReceiver {
 public:
  CanReceiver(socketcan::SocketCan& can, ActuatorTelemetry& telemetry) noexcept;
  ~CanReceiver();
  /// fifo_priority > 0: try SCHED_FIFO at that priority (false in *fifo_ok if refused).
  void start(int fifo_priority, bool* fifo_ok = nullptr);
  void stop();
  /// Snapshot of the receive-side error counters, safe from any thread (published by the
  /// receive thread after every frame; relaxed atomics, for logging and tests).
  struct Snapshot {
    std::uint64_t frames, transfers, crc_errors, toggle_errors, malformed, missed_start, tid_gaps,
        telemetry_malformed, timeouts, interrupted, duplicates, no_session;
  };
  Snapshot snapshot() const noexcept;
  std::uint64_t transfers() const noexcept { return transfers_.load(std::memory_order_relaxed); }

 private:
  void loop() noexcept;
  socketcan::SocketCan& can_;
  ActuatorTelemetry& telemetry_;
  dronecan::Reassembler rx_;
  std::atomic<bool> run_{false};
  std::atomic<std::uint64_t> transfers_{0};
  std::atomic<std::uint64_t> frames_{0}, crc_{0}, toggle_{0}, malformed_{0}, missed_{0}, gaps_{0}, timeouts_{0},
      interrupted_{0}, duplicates_{0}, no_session_{0};
  std::thread th_;
};

}  // namespace omav::drivers::can_hal
