#pragma once
// The reference the flight modes fly (issue 12), in flight time (t = 0 at take-off): one
// copyable, fixed-size object that the allocation half's mode machine sets and hands to the
// control half inside StateEstimate, so both halves evaluate the same reference without
// sharing mutable state. What it is depends on the mode that planned it:
//   kScenario  a built-in scenario or --trajectory file (an immutable Reference of the
//              composer: today's "fly the scenario from t = 0")
//   kHold      a constant pose (before the first plan: the pose the vehicle is armed in)
//   kTakeoff   the climb (core/reference/takeoff_reference.hpp), at rest at the top after it
//   kGoto      go-to / hold / stop (core/reference/goto_reference.hpp), at rest at the target
//   kLand      the descent (core/reference/land_reference.hpp), continued until touchdown
//   kTrack     a trajectory slot shifted to start at t_shift: blended on from the reference in
//              use (core/reference/reference_blend.hpp), then from t_end (the slot's last time)
//              a stop onto its last pose (a go-to from the moving end sample: a trajectory
//              that ends moving is brought to rest inside the bounds, not stopped dead)
// No pointer into itself (the blends take their base at evaluation), so copies are safe; the
// pointers it holds (scenario, trajectory slot) are to immutable objects of the composer.
// evaluate() is noexcept and allocation-free.
#include <cstdint>

#include "app/flight/trajectory_slots.hpp"
#include "core/reference/goto_reference.hpp"
#include "core/reference/hold_reference.hpp"
#include "core/reference/land_reference.hpp"
#include "core/reference/takeoff_reference.hpp"

namespace omav::flight {

enum class ReferenceKind : std::uint8_t { kHold = 0, kScenario, kTakeoff, kGoto, kLand, kTrack };
const char* to_string(ReferenceKind k) noexcept;

/// A Reference shifted in time: evaluate(t) = base.evaluate(t − t_shift).
class ShiftedReference final : public Reference {
 public:
  ShiftedReference(const Reference& base, double t_shift_s) noexcept : base_(&base), t_shift_s_(t_shift_s) {}
  ReferencePoint evaluate(double t_s) const noexcept override { return base_->evaluate(t_s - t_shift_s_); }
  const char* name() const noexcept override { return base_->name(); }

 private:
  const Reference* base_;
  double t_shift_s_;
};

class ModeReference final : public Reference {
 public:
  ReferencePoint evaluate(double t_s) const noexcept override;
  const char* name() const noexcept override { return to_string(kind_); }

  ReferenceKind kind() const noexcept { return kind_; }
  /// When the reference is at rest for good (takeoff top, go-to target, track stop); +inf
  /// for the scenario, the descent and while a track has not reached its stop.
  double settled_s() const noexcept;
  /// kTrack: the slot flown (-1 otherwise), the flight time its t = 0 lies at, its end.
  std::int32_t slot() const noexcept { return kind_ == ReferenceKind::kTrack ? slot_ : -1; }
  double track_end_s() const noexcept { return t_shift_s_ + (traj_ != nullptr ? traj_->end_s() : 0.0); }
  /// kLand: the final descent rate.
  double descent_rate_m_s() const noexcept { return land_.descent_rate_m_s(); }
  std::uint32_t generation() const noexcept { return gen_; }

  // ---- set by the mode machine (each call makes a new generation) ----
  void set_hold(const Vec3& p_W_m, const Quat& q_WB) noexcept;
  void set_scenario(const Reference& scenario) noexcept;
  void set_takeoff(const TakeoffReference& r) noexcept;
  void set_goto(const GotoReference& r) noexcept;
  void set_land(const LandReference& r) noexcept;
  /// traj in `slot`, its t = 0 at flight time t_shift; blend from the old reference; stop
  /// from the end sample onto the last pose.
  void set_track(const SampledTrajectory& traj, std::int32_t slot, double t_shift_s,
                 const ReferenceBlend& blend, const GotoReference& stop) noexcept;

 private:
  ReferenceKind kind_{ReferenceKind::kHold};
  std::uint32_t gen_{0};
  HoldReference hold_;
  const Reference* scenario_{nullptr};
  TakeoffReference takeoff_;
  GotoReference goto_;  // kGoto, and kTrack's stop
  LandReference land_;
  const SampledTrajectory* traj_{nullptr};
  std::int32_t slot_{-1};
  double t_shift_s_{0.0};
  ReferenceBlend blend_;
};

}  // namespace omav::flight
