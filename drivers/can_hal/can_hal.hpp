#pragma once
// Everything `omav_fc --hal can` needs, built in one place: the SocketCAN socket (filters for
// esc.Status and actuator.Status), the hal::ActuatorOutput over DroneCAN, the telemetry
// health and the receive thread. open() configures (may allocate, make syscalls, start the
// thread); after it, output() is used from the 200 Hz thread and health() from anywhere.
//
//   omav::drivers::can_hal::CanHal can;
//   if (!can.open(cfg.actuators, cfg.rx_fifo_priority, clock, &err)) ... // app/config/can_config
//   setup.actuator_output = &can.output();
//   ... each tick: can.health(now_ns).ok is the "actuators healthy" flag for the failsafe
//   can.close();
//
// Time base: the clock passed to open() and the now_ns given to health() must be absolute
// CLOCK_MONOTONIC nanoseconds — telemetry is stamped with CLOCK_MONOTONIC in the receive
// thread, and write() evaluates health() with clock.now_ns().
#include <memory>
#include <string>

#include "drivers/can_hal/actuator_telemetry.hpp"
#include "drivers/can_hal/can_actuator_output.hpp"
#include "drivers/can_hal/can_receiver.hpp"
#include "drivers/can_hal/frame_sink.hpp"
#include "drivers/socketcan/socketcan.hpp"

namespace omav::drivers::can_hal {

class CanHal {
 public:
  CanHal() = default;
  ~CanHal() { close(); }
  CanHal(const CanHal&) = delete;
  CanHal& operator=(const CanHal&) = delete;

  /// rx_fifo_priority > 0: receive thread SCHED_FIFO (refusal is reported in *warning).
  bool open(const CanActuatorParams& p, int rx_fifo_priority, const hal::Clock& clock, std::string* error,
            std::string* warning = nullptr);
  void close();

  CanActuatorOutput& output() noexcept { return *output_; }
  ActuatorTelemetry& telemetry() noexcept { return *telemetry_; }
  /// Not open: not ok.
  ActuatorHealth health(std::int64_t now_ns) const noexcept {
    if (!telemetry_) {
      ActuatorHealth h;
      h.ok = false;
      return h;
    }
    return telemetry_->health(now_ns);
  }
  const socketcan::SocketCan& socket() const noexcept { return can_; }
  CanReceiver::Snapshot rx() const noexcept { return receiver_->snapshot(); }

 private:
  socketcan::SocketCan can_;
  std::unique_ptr<SocketCanSink> sink_;
  std::unique_ptr<ActuatorTelemetry> telemetry_;
  std::unique_ptr<CanActuatorOutput> output_;
  std::unique_ptr<CanReceiver> receiver_;
};

}  // namespace omav::drivers::can_hal
