#pragma once
// Where the CAN HAL puts its frames: injected so tests capture frames without a socket.
// send() and send_batch() are real-time safe in every implementation: noexcept, non-blocking,
// no heap.
#include <cstddef>

#include "drivers/dronecan/can_frame.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace omav::drivers::can_hal {

using socketcan::TxResult;

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual TxResult send(const dronecan::CanFrame& f) noexcept = 0;
  /// frames[0, n) in order; stops at the first refused frame (it and the rest are not sent).
  /// Returns the number sent; *first_refusal = kSent if all went, else the refusal.
  /// Default: one send() per frame (test sinks); SocketCanSink: one sendmmsg.
  virtual std::size_t send_batch(const dronecan::CanFrame* frames, std::size_t n, TxResult* first_refusal) noexcept {
    *first_refusal = TxResult::kSent;
    for (std::size_t i = 0; i < n; ++i) {
      const TxResult r = send(frames[i]);
      if (r != TxResult::kSent) {
        *first_refusal = r;
        return i;
      }
    }
    return n;
  }
};

/// FrameSink over a SocketCan (which must outlive it).
class SocketCanSink final : public FrameSink {
 public:
  explicit SocketCanSink(socketcan::SocketCan& can) noexcept : can_(can) {}
  TxResult send(const dronecan::CanFrame& f) noexcept override { return can_.try_send(f); }
  std::size_t send_batch(const dronecan::CanFrame* frames, std::size_t n, TxResult* first_refusal) noexcept override {
    return can_.try_send_batch(frames, n, first_refusal);
  }

 private:
  socketcan::SocketCan& can_;
};

}  // namespace omav::drivers::can_hal
