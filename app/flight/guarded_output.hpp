#pragma once
// The last layer before the HAL: every command passes guard_command(), so a
// non-finite command is never written (the last good one, or zero rotors, goes out instead,
// and the event is counted for the failsafe machine). Write errors are counted as a streak.
// write() is noexcept, non-blocking and allocation-free.
#include <cstdint>

#include "app/flight/command_guard.hpp"
#include "hal/actuator_output.hpp"

namespace omav::flight {

class GuardedOutput final : public hal::ActuatorOutput {
 public:
  explicit GuardedOutput(hal::ActuatorOutput& inner) noexcept : inner_(inner) {}
  hal::OutputStatus write(const hal::ActuatorCommand& cmd_in) noexcept override {
    hal::ActuatorCommand cmd = cmd_in;
    last_invalid_ = !guard_command(cmd, last_good_);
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

}  // namespace omav::flight
