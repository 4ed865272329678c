#pragma once
// The actuator-error fault: from flight time actuator_error_at_s on, every write reports a
// bus error and nothing reaches the inner output (a dead bus). Between the flight step's
// output guard and the HAL, in both binaries. noexcept, allocation-free.
#include <cstdint>

#include "hal/actuator_output.hpp"
#include "hal/time_base.hpp"

namespace omav::faults {

class FaultyOutput final : public hal::ActuatorOutput {
 public:
  FaultyOutput(hal::ActuatorOutput& inner, double error_at_s) noexcept : inner_(inner), error_at_s_(error_at_s) {}
  /// The runtime instant of take-off (faults are timed from it); until then none is active.
  void set_takeoff(std::int64_t takeoff_ns) noexcept {
    takeoff_ns_ = takeoff_ns;
    flying_ = true;
  }
  hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override {
    if (flying_ && error_at_s_ >= 0.0 && hal::flight_time_s(cmd.stamp_ns, takeoff_ns_) >= error_at_s_)
      return hal::OutputStatus::kBusError;
    return inner_.write(cmd);
  }

 private:
  hal::ActuatorOutput& inner_;
  double error_at_s_;
  std::int64_t takeoff_ns_{0};
  bool flying_{false};
};

}  // namespace omav::faults
