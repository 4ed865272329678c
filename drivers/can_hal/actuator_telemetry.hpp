#pragma once
// ESC and servo telemetry -> actuator health, shared between the CAN receive thread (which
// calls on_transfer) and the 200 Hz thread / failsafe (which calls health() and
// note_commanded_tilt()). All state is in lock-free atomics; every method is noexcept, never
// blocks and never allocates.
//
// Faults (each a bit of ActuatorHealth::faults):
//  - ESC silent: no esc.Status for a configured ESC slot within esc_timeout_s;
//  - servo silent: no actuator.Status for a configured servo within servo_timeout_s;
//  - ESC errors: an ESC's error_count rose by more than esc_error_limit since its first report;
//  - tilt tracking: |commanded − reported tilt| above tilt_error_limit_rad for longer than
//    tilt_error_time_s (the servo slews, so short excursions are normal).
// With telemetry_required = false, silence is not a fault (errors and tracking still are).
#include <array>
#include <atomic>
#include <cstdint>

#include "drivers/can_hal/can_actuator_params.hpp"
#include "drivers/dronecan/reassembler.hpp"

namespace omav::drivers::can_hal {

inline constexpr int kMaxEscSlots = 20;

enum HealthFault : std::uint32_t {
  kEscSilent = 1u << 0,
  kServoSilent = 1u << 1,
  kEscErrors = 1u << 2,
  kTiltTracking = 1u << 3,
};

struct ActuatorHealth {
  bool ok{true};
  std::uint32_t faults{0};     // HealthFault bits
  int escs_silent{0};
  int servos_silent{0};
  int escs_erroring{0};
  int servos_off_track{0};
  double max_tilt_error_rad{0.0};  // over servos with a fresh report
};

struct EscTelemetry {
  bool seen{false};
  std::int64_t last_ns{0};
  std::uint32_t error_count{0};
  float voltage_V{0}, current_A{0}, temperature_K{0};
  std::int32_t rpm{0};
};

class ActuatorTelemetry {
 public:
  explicit ActuatorTelemetry(const CanActuatorParams& p) noexcept;

  /// Receive thread: consume a completed transfer (other types are ignored). Returns false
  /// if it was esc/actuator status with a malformed payload (counted).
  bool on_transfer(const dronecan::RxTransfer& t, std::int64_t now_ns) noexcept;
  /// 200 Hz thread: the tilt just commanded to servo u (after sign/offset).
  void note_commanded_tilt(int u, double position_rad) noexcept;
  /// Any thread.
  ActuatorHealth health(std::int64_t now_ns) const noexcept;
  EscTelemetry esc(int slot) const noexcept;
  double reported_tilt_rad(int u) const noexcept;
  double commanded_tilt_rad(int u) const noexcept;
  std::uint64_t malformed() const noexcept { return malformed_.load(std::memory_order_relaxed); }
  std::uint64_t unknown_index() const noexcept { return unknown_index_.load(std::memory_order_relaxed); }

 private:
  struct Esc {
    std::atomic<std::int64_t> last_ns{0};
    std::atomic<bool> seen{false};
    std::atomic<std::uint32_t> first_errors{0};
    std::atomic<std::uint32_t> errors{0};
    std::atomic<float> voltage{0}, current{0}, temperature{0};
    std::atomic<std::int32_t> rpm{0};
  };
  struct Servo {
    std::atomic<std::int64_t> last_ns{0};
    std::atomic<bool> seen{false};
    std::atomic<double> commanded{0.0};
    std::atomic<double> reported{0.0};
    std::atomic<std::int64_t> off_track_since_ns{-1};
  };
  int servo_of_actuator(int actuator_id) const noexcept;
  bool esc_slot_used(int slot) const noexcept;

  CanActuatorParams p_;
  std::array<Esc, kMaxEscSlots> esc_{};
  std::array<Servo, kMaxTiltUnits> servo_{};
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<std::uint64_t> unknown_index_{0};
};

}  // namespace omav::drivers::can_hal
