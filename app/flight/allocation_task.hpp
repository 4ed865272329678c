#pragma once
// The 200 Hz allocation inside FlightStep::allocate(): evaluate the wrench trajectory at
// this tick (w(t) = w0 + ẇ (t − t0), ẇ only inside its segment: WrenchTrajectory::rate_at),
// allocate it (eq. 6-8), write the actuator command to the HAL. Times are flight time. A non-finite wrench never reaches the HAL: the
// previous command is repeated and the event counted. step() is noexcept and allocation-free.
#include <array>
#include <cstdint>

#include "core/allocation/allocator.hpp"
#include "core/control/wrench_controller.hpp"
#include "hal/actuator_output.hpp"

namespace omav::flight {

struct AllocationTickResult {
  Wrench w_cmd;                  // the wrench allocated this tick (before saturation scaling)
  Vec6 wdot_applied{Vec6::Zero()};  // its rate as applied (eq. 8 input; zero outside a segment)
  AllocationResult alloc;        // tilt angles, rotor speeds, eq. 8 tilt rates, saturation
  hal::ActuatorCommand cmd;      // what was written
  hal::OutputStatus output{hal::OutputStatus::kOk};
  double tilt_step_rate_rad_s{0.0};  // max |Δα_cmd| / period over units (demanded slew rate)
  bool rejected{false};          // wrench invalid: previous command repeated
};

struct AllocationTaskCounters {
  std::uint64_t ticks{0};
  std::uint64_t saturated{0};
  std::uint64_t rejected{0};
  std::uint64_t output_errors{0};
};

class AllocationTask {
 public:
  AllocationTask(Allocator& allocator, hal::ActuatorOutput& output, double period_s) noexcept;

  /// Allocate the trajectory's wrench at flight time t_s and write the command stamped
  /// stamp_ns (runtime time). armed=false sends zero speeds.
  AllocationTickResult step(std::int64_t stamp_ns, double t_s, const WrenchTrajectory& traj, bool armed) noexcept;
  /// Allocate and write a wrench directly (PD failsafe, hover hold, idle).
  AllocationTickResult step_wrench(std::int64_t stamp_ns, const Wrench& w, const Vec6& wdot, bool armed) noexcept;
  /// Armed on the ground: rotors at zero (idle), every servo to its rest angle (0, or the
  /// locked angle), so a take-off starts from the neutral tilts whatever the last flight left.
  AllocationTickResult step_idle(std::int64_t stamp_ns) noexcept;

  const AllocationTaskCounters& counters() const noexcept { return n_; }
  const hal::ActuatorCommand& last_command() const noexcept { return last_cmd_; }

 private:
  // The command from these tilts and speeds (zero speeds unless armed), its tilt step rate,
  // the HAL write and its counters; becomes the last command.
  void emit(std::int64_t now_ns, const std::array<double, kMaxTiltUnits>& tilt_rad,
            const std::array<double, kMaxRotors>& rotor_speed_rad_s, bool armed, AllocationTickResult& r) noexcept;

  Allocator& alloc_;
  hal::ActuatorOutput& out_;
  double period_s_;
  AllocationTaskCounters n_;
  AllocationResult last_alloc_;
  hal::ActuatorCommand last_cmd_;
  bool has_last_{false};
};

}  // namespace omav::flight
