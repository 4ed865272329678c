#include "core/estimation/ekf_observer.hpp"

namespace omav {

bool EkfObserver::update(const RigidBodyState& z) noexcept {
  const EkfUpdateResult pose = ekf_.update_pose(z.p_W_m, z.q_WB);
  const EkfUpdateResult twist = ekf_.update_twist(z.v_B_m_s, z.w_B_rad_s);
  // A sample fused ungated after a gate lock-out (the state really moved) counts as accepted:
  // the filter now follows it, so the controller must too.
  const auto fused = [](EkfUpdateResult r) {
    return r == EkfUpdateResult::kAccepted || r == EkfUpdateResult::kAcceptedRecovery;
  };
  if (twist != EkfUpdateResult::kRejectedNaN && twist != EkfUpdateResult::kRejectedNumeric) {
    const double nis = ekf_.last_nis_twist();
    if (nis > ekf_.gate_threshold()) ++health_.twist_over_gate;
    if (nis > health_.twist_nis_max) health_.twist_nis_max = nis;
  }
  pose_ok_ = fused(pose);
  const bool ok = pose_ok_ && fused(twist);
  ++(ok ? health_.accepted : health_.rejected);
  return ok;
}

bool EkfObserver::update_with_age(const RigidBodyState& z, double age_s) noexcept {
  if (!(age_s <= ekf_.params().max_measurement_age_s)) {  // also a NaN age
    ++health_.late;
    pose_ok_ = false;
    return false;
  }
  return update(z);
}

}  // namespace omav
