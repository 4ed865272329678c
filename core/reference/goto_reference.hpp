#pragma once
// Go-to: from the reference in use at t0 (any sample: moving, accelerating, rotating) to a
// target pose (position + attitude; a yaw-only target is simply quat_from_euler_zyx(yaw, 0,
// 0)), ending at rest, C³ in position and attitude, with the shortest duration inside the
// NMPC's wrench and wrench-rate bounds scaled by a margin.
//
// It is the blend of core/reference/reference_blend.hpp onto the hold reference at the
// target: p(t) = p_T + δ(t − t0), q(t) = q_T ⊗ exp(ψ(t − t0)/2), δ and ψ degree-7
// polynomials per axis matching p, v, a, j and q, ω, ω̇, ω̈ of the start at t0 and reaching
// zero with zero derivatives at t0 + T (so the vehicle arrives at rest at the target; for a
// start at rest ψ moves along the shortest rotation q_T⁻¹q0). Before t0: the start sample;
// from t0 + T: the target at rest. Derivation, duration search and its bounded cost (at most
// kPlanMaxEvaluations evaluations) are in core/reference/reference_blend.hpp.
// plan() and evaluate() are noexcept and allocation-free (real-time threads, once per command
// for plan(), at the NMPC rate for evaluate()).
#include "core/reference/hold_reference.hpp"
#include "core/reference/reference_blend.hpp"

namespace omav {

class GotoReference final : public Reference {
 public:
  /// Plans the shortest go-to inside pp.margin × `nmpc_bounds`. On kOk this reference becomes
  /// it; otherwise it is left unchanged (the plan says why: `worst` at max_duration_s).
  ReferencePlan plan(const ReferencePoint& start, double t0_s, const Vec3& target_p_W_m,
                     const Quat& target_q_WB, const RigidBodyParams& model,
                     const WrenchBounds& nmpc_bounds, const ReferencePlanParams& pp) noexcept;
  /// A go-to of the given duration (> 0), no bound check (tests, fixed-time manoeuvres).
  void set(const ReferencePoint& start, double t0_s, const Vec3& target_p_W_m,
           const Quat& target_q_WB, double duration_s) noexcept;

  ReferencePoint evaluate(double t_s) const noexcept override {
    return blend_.evaluate(target_, t_s);
  }
  const char* name() const noexcept override { return "goto"; }
  double start_s() const noexcept { return blend_.start_s(); }
  double end_s() const noexcept { return blend_.end_s(); }  // at rest at the target from here

 private:
  HoldReference target_;
  ReferenceBlend blend_;
};

}  // namespace omav
