#pragma once
// Time and sample bookkeeping around DisturbanceEkf for the flight stack (paper Fig. 4: the
// observer feeds Δf̂, Δτ̂ to the NMPC). The 200 Hz allocation step calls step(t, w_cmd) with the
// wrench it commands; whenever the state input has a sample, on_measurement() is called with it.
// A sample is fused only if it is new (seq changed), valid and not older than
// max_measurement_age_s; otherwise the filter just predicts (late/invalid samples counted).
// The first valid sample initialises the filter. All calls are noexcept, never allocate and
// never block. Not thread-safe: one owner (the allocation step); publish disturbance() to the
// controller through the stack's own hand-over.
#include <cstdint>

#include "core/estimation/disturbance_ekf.hpp"

namespace omav {

struct ObserverCounters {
  std::uint64_t samples_fused{0};     // samples handed to the EKF (pose + twist updates)
  std::uint64_t samples_late{0};      // older than max_measurement_age_s: not fused
  std::uint64_t samples_invalid{0};   // source said invalid: not fused
  std::uint64_t samples_repeated{0};  // same seq as the last one: nothing new
};

class DisturbanceObserver {
 public:
  DisturbanceObserver(const RigidBodyParams& model, const DisturbanceEkfParams& params) noexcept;

  /// Forget everything; the next valid sample re-initialises. noexcept, no heap.
  void reset() noexcept;

  /// Allocation step at t_s: propagate from the previous step with the wrench held since
  /// then, then hold w_cmd_B until the next step. noexcept, no heap, no blocking.
  void step(double t_s, const Wrench& w_cmd_B) noexcept;

  /// A state sample valid at stamp_s. noexcept, no heap, no blocking.
  void on_measurement(const RigidBodyState& z, double stamp_s, std::uint32_t seq,
                      bool valid) noexcept;

  bool initialised() const noexcept { return initialised_; }
  /// Δf̂_W, Δτ̂_B (zero until initialised).
  Disturbance disturbance() const noexcept { return initialised_ ? ekf_.disturbance() : Disturbance{}; }
  const DisturbanceEkf& ekf() const noexcept { return ekf_; }
  const ObserverCounters& counters() const noexcept { return counters_; }

 private:
  DisturbanceEkf ekf_;
  bool initialised_{false};
  bool have_step_{false};
  bool have_seq_{false};
  double t_last_s_{0.0};
  std::uint32_t last_seq_{0};
  Wrench w_held_;
  ObserverCounters counters_;
};

}  // namespace omav
