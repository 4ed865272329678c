#pragma once
// Interface of a disturbance observer (paper section III-C) as the flight stack drives it:
// predict() at the allocation rate with the wrench actually commanded (eq. 18's input),
// update() whenever a new pose/twist sample arrives (eq. 19), estimate() read by the
// controller each control tick (eq. 11: Δf_k = Δf̂(t), Δτ_k = Δτ̂(t)).
// All calls are noexcept, allocation-free and real-time safe.
#include <cstdint>

#include "core/model/rigid_body.hpp"

namespace omav {

/// What an observer did with the samples it was offered (for telemetry).
struct ObserverHealth {
  std::uint64_t accepted{0};  // samples fused
  std::uint64_t rejected{0};  // samples refused: gate (outlier), NaN or numeric failure
  std::uint64_t late{0};      // samples refused as older than the observer's age limit
  std::uint64_t resyncs{0};   // samples taken as they are after a gap (resync)
  // Twist innovations (eq. 19) of the samples offered: how many had a normalised innovation
  // squared above the gate (rejected, or fused ungated in a recovery), and the largest NIS.
  // How meaningful the twist gate is: a model without actuator dynamics exceeds it after
  // abrupt command changes (docs/steep-attitude.md). 0 for observers without a gate.
  std::uint64_t twist_over_gate{0};
  double twist_nis_max{0.0};
};

class DisturbanceObserver {
 public:
  virtual ~DisturbanceObserver() = default;
  /// Propagate by dt with the commanded body wrench.
  virtual void predict(const Wrench& w_cmd, double dt_s) noexcept = 0;
  /// Fuse a pose + twist sample; returns false if it was rejected (gate, NaN).
  virtual bool update(const RigidBodyState& z) noexcept = 0;
  /// As update() for a sample taken age_s ago: one older than the observer's limit (or with
  /// a NaN age) is not fused and returns false.
  virtual bool update_with_age(const RigidBodyState& z, double age_s) noexcept = 0;
  /// Whether the pose (position, attitude) of the last sample offered was fused: the check a
  /// controller's input needs (a glitching pose source shows as a pose outlier). A twist
  /// rejected alone is model mismatch more often than a bad sample (the filter has no
  /// actuator dynamics, so abrupt command changes move the vehicle unlike its prediction):
  /// the filter skips it, the controller may still fly on the sample.
  virtual bool pose_accepted() const noexcept = 0;
  /// After a gap in the samples: take the state from this sample without gating it, keep
  /// the disturbance estimate. Returns false if the sample is unusable (NaN).
  virtual bool resync(const RigidBodyState& z) noexcept = 0;
  /// Current estimate: Δf in the world frame, Δτ in the body frame.
  virtual Disturbance estimate() const noexcept = 0;
  /// Re-initialise around a state (disturbance estimate to zero).
  virtual void reset(const RigidBodyState& x) noexcept = 0;
  virtual const char* name() const noexcept = 0;
  virtual ObserverHealth health() const noexcept = 0;
};

}  // namespace omav
