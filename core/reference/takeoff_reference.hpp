#pragma once
// Takeoff: from the start sample (normally the pose on the ground at rest) straight up by a
// height, attitude held, peak vertical speed and acceleration from TakeoffParams, then at
// rest at the top (hold there). The vertical profile is core/reference/vertical_profile.hpp;
// a start that is not exactly at rest on it is blended on (core/reference/reference_blend.hpp)
// with the shortest blend inside the bounds. plan() checks the whole climb against
// pp.margin × NMPC bounds. noexcept, no heap.
#include "core/reference/reference_blend.hpp"
#include "core/reference/vertical_profile.hpp"

namespace omav {

class TakeoffReference final : public Reference {
 public:
  /// height_m > 0 (pass params.height_m when the command names none). On kOk this reference
  /// becomes the climb; otherwise it is left unchanged.
  ReferencePlan plan(const ReferencePoint& start, double t0_s, double height_m,
                     const TakeoffParams& params, const RigidBodyParams& model,
                     const WrenchBounds& nmpc_bounds, const ReferencePlanParams& pp) noexcept {
    if (!std::isfinite(height_m) || !(height_m > 0.0) || !(params.climb_rate_m_s > 0.0) ||
        !std::isfinite(params.climb_rate_m_s) || !(params.accel_m_s2 > 0.0) ||
        !std::isfinite(params.accel_m_s2) || !reference_point_valid(start))
      return ReferencePlan{};  // kBadInput
    VerticalProfile climb;
    climb.set(start.p_W_m, start.q_WB, t0_s, +1.0, params.climb_rate_m_s, params.accel_m_s2,
              height_m);
    ReferenceBlend blend;
    const ReferencePlan p =
        plan_blend(climb, start, t0_s, model, nmpc_bounds, pp, blend, climb.end_s());
    if (p.ok()) {
      climb_ = climb;
      blend_ = blend;
    }
    return p;
  }
  ReferencePoint evaluate(double t_s) const noexcept override {
    return blend_.evaluate(climb_, t_s);
  }
  const char* name() const noexcept override { return "takeoff"; }
  /// At rest at the top from here on.
  double end_s() const noexcept {
    return climb_.end_s() > blend_.end_s() ? climb_.end_s() : blend_.end_s();
  }

 private:
  VerticalProfile climb_;
  ReferenceBlend blend_;
};

}  // namespace omav
