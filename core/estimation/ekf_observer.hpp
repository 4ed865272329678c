#pragma once
// The disturbance EKF behind the flight stack's DisturbanceObserver interface
// (core/control/disturbance_observer.hpp): predict() at the allocation rate with the wrench
// commanded from now on, update() with each new pose/twist sample (pose and twist are gated
// separately), estimate() read by the controller (eq. 11). update_with_age() additionally
// refuses a sample older than max_measurement_age_s (prediction only; counted as late).
// All calls are noexcept, never allocate and never block. Not thread-safe: one owner.
#include <cstdint>

#include "core/control/disturbance_observer.hpp"
#include "core/estimation/disturbance_ekf.hpp"

namespace omav {

class EkfObserver final : public DisturbanceObserver {
 public:
  EkfObserver(const RigidBodyParams& model, const DisturbanceEkfParams& params) noexcept
      : ekf_(model, params) {}

  void predict(const Wrench& w_cmd, double dt_s) noexcept override { ekf_.predict(w_cmd, dt_s); }
  /// Fuse pose then twist; false if either was rejected (gate, NaN, numeric). A sample fused
  /// ungated in a gate lock-out recovery counts as accepted.
  bool update(const RigidBodyState& z) noexcept override;
  /// As update(), but a sample older than max_measurement_age_s (or with a NaN age) is not
  /// fused: the filter keeps predicting and the sample is counted in late_samples().
  bool update_with_age(const RigidBodyState& z, double age_s) noexcept override;
  bool pose_accepted() const noexcept override { return pose_ok_; }
  bool resync(const RigidBodyState& z) noexcept override {
    const bool ok = ekf_.resync(z);
    pose_ok_ = ok;
    ++(ok ? health_.resyncs : health_.rejected);
    return ok;
  }
  Disturbance estimate() const noexcept override { return ekf_.disturbance(); }
  void reset(const RigidBodyState& x) noexcept override { ekf_.reset(x); }
  const char* name() const noexcept override { return "ekf"; }
  /// Per sample (pose and twist counted as one): accepted if both were fused.
  ObserverHealth health() const noexcept override { return health_; }

  const DisturbanceEkf& ekf() const noexcept { return ekf_; }
  std::uint64_t late_samples() const noexcept { return health_.late; }

 private:
  DisturbanceEkf ekf_;
  ObserverHealth health_;
  bool pose_ok_{false};
};

}  // namespace omav
