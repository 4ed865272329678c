#pragma once
// hal::ActuatorOutput over DroneCAN: each write() (one 200 Hz allocation tick) becomes one
// uavcan.equipment.esc.RawCommand transfer (all ESC slots; 12 ESCs = 4 frames) and one
// uavcan.equipment.actuator.ArrayCommand transfer (one position command per servo; 6 servos
// = 4 frames); a uavcan.protocol.NodeStatus heartbeat goes out every node_status_period_s.
//
// Mapping (config `can:`): rotor r -> slot esc_index[r], raw = direction[r] * map(ω_r) with
// map(ω) = 0 for ω ≤ 0, else raw_min + (raw_max − raw_min)·clamp((ω − ω_min)/(ω_max − ω_min))
// rounded; unit u -> actuator_id[u], position = servo_sign[u]·α_u + servo_offset_rad[u].
// Disarmed: every ESC slot gets 0 and the servos hold their last position (re-sent).
//
// Batched transmit: the tick's frames (RawCommand, then ArrayCommand, then NodeStatus when due)
// go to the FrameSink as ONE batch (SocketCanSink: one sendmmsg syscall for all of them).
// Drop policy (bounded, never blocking; drop-newest): if a frame is refused (queue full / link
// down), that frame and every later frame of the tick are not sent: the transfer it belongs to
// (a partial transfer is useless; the receiver discards it by toggle/timeout) and every later
// transfer of the tick count as dropped; the next tick's transfers supersede them. A command
// with a non-finite value or the wrong sizes is rejected whole (nothing sent, counted,
// kDropped): NaN never reaches the motors.
//
// Time: write() reads the injected clock once per call, unless set_command_clock() gave a
// CommandClock, which maps the command's own stamp onto the clock's time base (omav_fc: the
// runtime's tick time + t0 = CLOCK_MONOTONIC) without a clock read — under User-Mode Linux
// every clock_gettime is a syscall.
//
// Return value: kOk; kDropped (a transfer dropped because the queue was full, or an invalid
// command); kBusError (link down or other send error; also — when health_fault_fails_write —
// while the telemetry health is faulty, so the runtime's failsafe, which counts write errors,
// reacts to silent/erroring ESCs and servos; the frames are still sent in that case).
//
// write() is real-time safe: noexcept, never blocks, no heap, no string formatting.
#include <atomic>
#include <cstdint>

#include "drivers/can_hal/actuator_telemetry.hpp"
#include "drivers/can_hal/can_actuator_params.hpp"
#include "drivers/can_hal/frame_sink.hpp"
#include "drivers/dronecan/transfer.hpp"
#include "hal/actuator_output.hpp"
#include "hal/clock.hpp"

namespace omav::drivers::can_hal {

struct CanOutputCounters {
  std::atomic<std::uint64_t> writes{0};
  std::atomic<std::uint64_t> invalid_commands{0};
  std::atomic<std::uint64_t> transfers_sent{0};
  std::atomic<std::uint64_t> transfers_dropped{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> health_faulty_writes{0};
  std::atomic<std::uint64_t> node_status_sent{0};
};

/// Maps a command's stamp_ns to the output clock's time base (absolute CLOCK_MONOTONIC for
/// CanHal). Real-time safe. A negative result means "unknown": write() reads the clock.
class CommandClock {
 public:
  virtual ~CommandClock() = default;
  virtual std::int64_t now_ns(const hal::ActuatorCommand& cmd) const noexcept = 0;
};

class CanActuatorOutput final : public hal::ActuatorOutput {
 public:
  /// sink, clock and telemetry must outlive this object. telemetry may be null (no health).
  CanActuatorOutput(const CanActuatorParams& p, FrameSink& sink, const hal::Clock& clock,
                    ActuatorTelemetry* telemetry) noexcept;

  hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override;

  /// The raw command for a rotor speed (before the direction sign; rotor_raw_map.hpp). Pure.
  int raw_for_speed(double w_rad_s) const noexcept;
  /// Inverse of raw_for_speed on (raw_min, raw_max]: for tools and tests. Pure.
  double speed_for_raw(int raw) const noexcept;

  /// Before the 200 Hz thread starts; must outlive this object (nullptr: the clock).
  void set_command_clock(const CommandClock* c) noexcept { cmd_clock_ = c; }

  const CanOutputCounters& counters() const noexcept { return counters_; }

  /// Frames of one tick: three transfers (RawCommand, ArrayCommand, NodeStatus).
  static constexpr std::size_t kMaxTickFrames = 3 * dronecan::kMaxFramesPerTransfer;

 private:
  /// Append one transfer's frames to tick_; false (counted as dropped) if it made no frame.
  bool add_transfer(const dronecan::DataType& t, std::uint8_t prio, dronecan::TransferIdCounter& tid,
                    const std::uint8_t* payload, std::size_t n, std::int64_t stamp_ns) noexcept;
  bool add_node_status(std::int64_t now_ns, bool healthy) noexcept;

  CanActuatorParams p_;
  bool params_ok_{false};
  FrameSink& sink_;
  const hal::Clock& clock_;
  ActuatorTelemetry* telemetry_;
  dronecan::TransferIdCounter tid_esc_, tid_servo_, tid_status_;
  std::array<double, kMaxTiltUnits> last_tilt_rad_{};
  std::int64_t start_ns_{-1};
  std::int64_t next_status_ns_{0};
  const CommandClock* cmd_clock_{nullptr};
  CanOutputCounters counters_;
  // The tick being assembled (200 Hz thread only).
  std::array<dronecan::CanFrame, kMaxTickFrames> tick_{};
  std::size_t tick_n_{0};
  std::array<std::size_t, 3> xfer_end_{};  // frame index one past each transfer's last frame
  std::size_t n_xfers_{0};
};

}  // namespace omav::drivers::can_hal
