#pragma once
// Land: from the reference in use at t0 (any sample; a moving one is blended on with the
// shortest blend inside the bounds, core/reference/reference_blend.hpp) down at the start's
// x, y and attitude, accelerating smoothly (≤ LandParams::accel_m_s2) to descent_rate_m_s and
// then descending at that rate for ever, below the start height and below the ground:
// touchdown detection (and disarm) is the mode machine's job. plan() checks the blend and the
// acceleration phase against pp.margin × NMPC bounds (after both, the demand is constant:
// hover at the held attitude). noexcept, no heap.
#include "core/reference/reference_blend.hpp"
#include "core/reference/vertical_profile.hpp"

namespace omav {

class LandReference final : public Reference {
 public:
  /// On kOk this reference becomes the descent; otherwise it is left unchanged.
  ReferencePlan plan(const ReferencePoint& start, double t0_s, const LandParams& params,
                     const RigidBodyParams& model, const WrenchBounds& nmpc_bounds,
                     const ReferencePlanParams& pp) noexcept {
    if (!(params.descent_rate_m_s > 0.0) || !std::isfinite(params.descent_rate_m_s) ||
        !(params.accel_m_s2 > 0.0) || !std::isfinite(params.accel_m_s2) ||
        !reference_point_valid(start))
      return ReferencePlan{};  // kBadInput
    VerticalProfile descent;
    descent.set(start.p_W_m, start.q_WB, t0_s, -1.0, params.descent_rate_m_s,
                params.accel_m_s2, std::numeric_limits<double>::infinity());
    ReferenceBlend blend;
    const ReferencePlan p =
        plan_blend(descent, start, t0_s, model, nmpc_bounds, pp, blend, descent.ramp_end_s());
    if (p.ok()) {
      descent_ = descent;
      blend_ = blend;
      descent_rate_m_s_ = params.descent_rate_m_s;
    }
    return p;
  }
  ReferencePoint evaluate(double t_s) const noexcept override {
    return blend_.evaluate(descent_, t_s);
  }
  const char* name() const noexcept override { return "land"; }
  /// The final vertical speed (m/s, downwards), for touchdown detection.
  double descent_rate_m_s() const noexcept { return descent_rate_m_s_; }
  /// From here on the reference descends at exactly descent_rate_m_s.
  double steady_s() const noexcept {
    return descent_.ramp_end_s() > blend_.end_s() ? descent_.ramp_end_s() : blend_.end_s();
  }

 private:
  VerticalProfile descent_;
  ReferenceBlend blend_;
  double descent_rate_m_s_{0.0};
};

}  // namespace omav
