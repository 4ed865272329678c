#pragma once
// Continuous switch to a new reference: from the old reference's sample at the switch time
// t_s onto `next` (a Reference defined from t_s on, e.g. a streamed trajectory), so that
// nothing in the ReferencePoint jumps at t_s (p, v, a, j, q, ω, ω̇, ω̈ equal the old sample:
// no jump in the feed-forward wrench or its rate) and the result is `next` exactly from
// t_s + T on. The correction and the choice of T are those of
// core/reference/reference_blend.hpp (base = next). `next` is not owned: it must stay valid
// and unchanged while this reference is in use. noexcept, no heap.
#include "core/reference/reference_blend.hpp"

namespace omav {

class BlendedReference final : public Reference {
 public:
  /// Blend of the given duration (> 0), no bound check.
  void set(const ReferencePoint& old_at_ts, const Reference& next, double t_s,
           double blend_s) noexcept {
    next_ = &next;
    blend_.init(old_at_ts, next.evaluate(t_s), t_s, blend_s);
  }
  /// The shortest blend inside pp.margin × nmpc_bounds (the window [t_s, t_s + T] is checked,
  /// `next` included). On kOk this reference becomes it; otherwise it is left unchanged.
  ReferencePlan plan(const ReferencePoint& old_at_ts, const Reference& next, double t_s,
                     const RigidBodyParams& model, const WrenchBounds& nmpc_bounds,
                     const ReferencePlanParams& pp) noexcept {
    ReferenceBlend blend;
    const ReferencePlan p = plan_blend(next, old_at_ts, t_s, model, nmpc_bounds, pp, blend);
    if (p.ok()) {
      next_ = &next;
      blend_ = blend;
    }
    return p;
  }

  /// Before set()/plan(): the default sample (identity at the origin).
  ReferencePoint evaluate(double t_s) const noexcept override {
    return next_ != nullptr ? blend_.evaluate(*next_, t_s) : ReferencePoint{};
  }
  const char* name() const noexcept override { return "blended"; }
  double start_s() const noexcept { return blend_.start_s(); }
  double end_s() const noexcept { return blend_.end_s(); }  // equals `next` from here

 private:
  const Reference* next_{nullptr};
  ReferenceBlend blend_;
};

}  // namespace omav
