#pragma once
// Where the CAN HAL puts its frames: injected so tests capture frames without a socket.
// send() is real-time safe in every implementation: noexcept, non-blocking, no heap.
#include "drivers/dronecan/can_frame.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace omav::drivers::can_hal {

using socketcan::TxResult;

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual TxResult send(const dronecan::CanFrame& f) noexcept = 0;
};

/// FrameSink over a SocketCan (which must outlive it).
class SocketCanSink final : public FrameSink {
 public:
  explicit SocketCanSink(socketcan::SocketCan& can) noexcept : can_(can) {}
  TxResult send(const dronecan::CanFrame& f) noexcept override { return can_.try_send(f); }

 private:
  socketcan::SocketCan& can_;
};

}  // namespace omav::drivers::can_hal
