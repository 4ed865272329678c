#pragma once
// State-sample faults of a FaultPlan (state-stale, -nan, -jump, -attitude, -future, -past),
// applied by both binaries to each sample read from the HAL before it reaches the flight
// step. Counts new samples by their seq. noexcept, allocation-free.
#include <cmath>
#include <cstdint>
#include <limits>

#include "app/faults/fault_plan.hpp"
#include "core/math/quaternion.hpp"
#include "hal/state_input.hpp"
#include "hal/time_base.hpp"

namespace omav::faults {

class SampleFaults {
 public:
  explicit SampleFaults(const FaultPlan& p) noexcept : p_(p) {}

  /// Corrupt m in place as the plan says at flight time t_s (flying = taken off: faults are
  /// timed from take-off and inactive before).
  void apply(bool flying, double t_s, hal::StateMeasurement& m) noexcept {
    auto due = [&](double at) { return flying && at >= 0.0 && t_s >= at; };
    const bool fresh = !have_held_ || m.seq != last_seq_;
    const bool silent = due(p_.state_stale_at_s) || (due(p_.state_future_at_s) && stamp_done_) ||
                        (due(p_.state_past_at_s) && stamp_done_);
    if (!fresh || (silent && have_held_)) {
      m = held_;  // a repeat reads the same (corrupted) sample; a silent input repeats the last
      return;
    }
    last_seq_ = m.seq;
    if (due(p_.state_nan_at_s) && (p_.state_nan_samples == 0 || nan_done_ < p_.state_nan_samples)) {
      ++nan_done_;
      ++injected_;
      m.x.p_W_m.x() = std::numeric_limits<double>::quiet_NaN();
    }
    if (due(p_.state_jump_at_s) && jump_done_ < kGlitchSamples) {
      ++jump_done_;
      ++injected_;
      m.x.p_W_m.x() += p_.state_jump_m;
    }
    if (due(p_.state_attitude_at_s) && att_done_ < kGlitchSamples) {
      ++att_done_;
      ++injected_;
      m.x.q_WB = m.x.q_WB * quat_exp(Vec3(p_.state_attitude_deg * M_PI / 180.0, 0.0, 0.0));
    }
    if (!stamp_done_ && (due(p_.state_future_at_s) || due(p_.state_past_at_s))) {
      stamp_done_ = true;  // one sample with a forged stamp, then silence
      ++injected_;
      const double off_s = due(p_.state_future_at_s) ? p_.state_future_s : -p_.state_past_s;
      m.stamp_ns = hal::saturating_add(m.stamp_ns, static_cast<std::int64_t>(off_s * 1e9));
    }
    held_ = m;
    have_held_ = true;
  }
  /// Samples corrupted so far.
  std::uint64_t injected() const noexcept { return injected_; }

  /// A glitch lasts two samples: at 200 Hz samples and a 100 Hz control step, one of them is
  /// what the controller would read.
  static constexpr int kGlitchSamples = 2;

 private:
  FaultPlan p_;
  std::uint32_t last_seq_{0};
  hal::StateMeasurement held_;
  bool have_held_{false};
  int nan_done_{0}, jump_done_{0}, att_done_{0};
  bool stamp_done_{false};
  std::uint64_t injected_{0};
};

}  // namespace omav::faults
