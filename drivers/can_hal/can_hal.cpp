#include "drivers/can_hal/can_hal.hpp"

#include "drivers/dronecan/data_types.hpp"

namespace omav::drivers::can_hal {

bool CanHal::open(const CanActuatorParams& p, int rx_fifo_priority, const hal::Clock& clock, std::string* error,
                  std::string* warning) {
  close();
  socketcan::SocketCanConfig sc;
  sc.iface = p.iface;
  sc.sndbuf_bytes = p.sndbuf_bytes;
  sc.rcvbuf_bytes = 1 << 20;  // ~1000 frames: rides out a 1 s receive-thread stall at 50 Hz telemetry
  sc.accept_type_ids[0] = dronecan::kEscStatus.id;
  sc.accept_type_ids[1] = dronecan::kActuatorStatus.id;
  sc.n_accept = 2;
  if (!can_.open(sc, error)) return false;
  sink_ = std::make_unique<SocketCanSink>(can_);
  telemetry_ = std::make_unique<ActuatorTelemetry>(p);
  output_ = std::make_unique<CanActuatorOutput>(p, *sink_, clock, telemetry_.get());
  receiver_ = std::make_unique<CanReceiver>(can_, *telemetry_);
  bool fifo_ok = false;
  receiver_->start(rx_fifo_priority, &fifo_ok);
  if (rx_fifo_priority > 0 && !fifo_ok && warning != nullptr)
    *warning = "CAN receive thread: SCHED_FIFO " + std::to_string(rx_fifo_priority) +
               " refused, running SCHED_OTHER (grant CAP_SYS_NICE or RLIMIT_RTPRIO)";
  return true;
}

void CanHal::close() {
  if (receiver_) receiver_->stop();
  receiver_.reset();
  output_.reset();
  telemetry_.reset();
  sink_.reset();
  can_.close();
}

}  // namespace omav::drivers::can_hal
