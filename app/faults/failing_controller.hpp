#pragma once
// The nmpc-fail fault: wraps a controller; from flight time fail_at_s on (ControllerInput::t_s
// is flight time), compute() reports kFailed. noexcept, allocation-free.
#include "core/control/wrench_controller.hpp"

namespace omav::faults {

class FailingController final : public WrenchController {
 public:
  FailingController(WrenchController& inner, double fail_at_s) noexcept : inner_(inner), fail_at_s_(fail_at_s) {}
  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override {
    const ControllerStatus s = inner_.compute(in, out);
    if (fail_at_s_ >= 0.0 && in.t_s >= fail_at_s_) return ControllerStatus::kFailed;
    return s;
  }
  void prepare(double t_next_s) noexcept override { inner_.prepare(t_next_s); }
  void reset(const ControllerInput& in) noexcept override { inner_.reset(in); }
  const char* name() const noexcept override { return inner_.name(); }

 private:
  WrenchController& inner_;
  double fail_at_s_;
};

}  // namespace omav::faults
