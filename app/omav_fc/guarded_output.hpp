#pragma once
// The last layer before the HAL: every command passes runtime::guard_command(), so a
// non-finite command is never written (the last good one, or zero rotors, goes out instead,
// and the event is counted for the failsafe machine). Write errors are counted as a streak.
// write() is noexcept, non-blocking and allocation-free.
#include <atomic>
#include <cstdint>

#include "app/runtime/command_guard.hpp"
#include "core/control/wrench_controller.hpp"
#include "hal/actuator_output.hpp"

namespace omav::fc {

class GuardedOutput final : public hal::ActuatorOutput {
 public:
  explicit GuardedOutput(hal::ActuatorOutput& inner) noexcept : inner_(inner) {}
  hal::OutputStatus write(const hal::ActuatorCommand& cmd_in) noexcept override {
    hal::ActuatorCommand cmd = cmd_in;
    last_invalid_ = !runtime::guard_command(cmd, last_good_);
    if (last_invalid_) ++blocked_;
    const hal::OutputStatus s = inner_.write(cmd);
    if (s == hal::OutputStatus::kOk) {
      error_streak_ = 0;
    } else {
      ++error_streak_;
      ++errors_;
    }
    ++writes_;
    last_sent_ = cmd;
    return s;
  }
  bool last_invalid() const noexcept { return last_invalid_; }
  int error_streak() const noexcept { return error_streak_; }
  std::uint64_t blocked() const noexcept { return blocked_; }
  std::uint64_t errors() const noexcept { return errors_; }
  std::uint64_t writes() const noexcept { return writes_; }
  const hal::ActuatorCommand& last_sent() const noexcept { return last_sent_; }

 private:
  hal::ActuatorOutput& inner_;
  hal::ActuatorCommand last_good_;
  hal::ActuatorCommand last_sent_;
  bool last_invalid_{false};
  int error_streak_{0};
  std::uint64_t blocked_{0};
  std::uint64_t errors_{0};
  std::uint64_t writes_{0};
};

/// A reference shifted in time: evaluate(t) = inner(t − t_takeoff), so the scenario starts
/// at take-off. The shift is set once by the allocation thread (lock-free atomic).
class TakeoffReference final : public Reference {
 public:
  explicit TakeoffReference(const Reference& inner) noexcept : inner_(inner) {}
  ReferencePoint evaluate(double t_s) const noexcept override {
    return inner_.evaluate(t_s - t0_s_.load(std::memory_order_relaxed));
  }
  const char* name() const noexcept override { return inner_.name(); }
  void set_takeoff_rt(double t_s) noexcept { t0_s_.store(t_s, std::memory_order_relaxed); }
  double takeoff_s() const noexcept { return t0_s_.load(std::memory_order_relaxed); }

 private:
  const Reference& inner_;
  std::atomic<double> t0_s_{0.0};
};

/// Wraps a controller; from flight time fail_at_s on, compute() reports kFailed (fault
/// injection for the failsafe tests).
class FaultInjectingController final : public WrenchController {
 public:
  FaultInjectingController(WrenchController& inner, double fail_at_s, const TakeoffReference& clock) noexcept
      : inner_(inner), fail_at_s_(fail_at_s), clock_(clock) {}
  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override {
    const ControllerStatus s = inner_.compute(in, out);
    const double t_flight = in.t_s - clock_.takeoff_s();
    if (fail_at_s_ >= 0.0 && clock_.takeoff_s() > 0.0 && t_flight >= fail_at_s_) return ControllerStatus::kFailed;
    return s;
  }
  void prepare(double t_next_s) noexcept override { inner_.prepare(t_next_s); }
  void reset(const ControllerInput& in) noexcept override { inner_.reset(in); }
  const char* name() const noexcept override { return inner_.name(); }

 private:
  WrenchController& inner_;
  double fail_at_s_;
  const TakeoffReference& clock_;
};

}  // namespace omav::fc
