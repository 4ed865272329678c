#include "core/reference/goto_reference.hpp"

#include <cmath>

namespace omav {

ReferencePlan GotoReference::plan(const ReferencePoint& start, double t0_s,
                                  const Vec3& target_p_W_m, const Quat& target_q_WB,
                                  const RigidBodyParams& model, const WrenchBounds& nmpc_bounds,
                                  const ReferencePlanParams& pp) noexcept {
  if (!target_p_W_m.allFinite() || !target_q_WB.coeffs().allFinite() ||
      !(std::fabs(target_q_WB.norm() - 1.0) <= 1e-6))
    return ReferencePlan{};  // kBadInput
  const HoldReference target(target_p_W_m, target_q_WB);
  ReferenceBlend blend;
  const ReferencePlan plan = plan_blend(target, start, t0_s, model, nmpc_bounds, pp, blend);
  if (plan.ok()) {
    target_ = target;
    blend_ = blend;
  }
  return plan;
}

void GotoReference::set(const ReferencePoint& start, double t0_s, const Vec3& target_p_W_m,
                        const Quat& target_q_WB, double duration_s) noexcept {
  target_.set(target_p_W_m, target_q_WB);
  blend_.init(start, target_.evaluate(t0_s), t0_s, duration_s);
}

}  // namespace omav
