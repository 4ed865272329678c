#include "core/estimation/ekf_observer.hpp"

namespace omav {

bool EkfObserver::update(const RigidBodyState& z) noexcept {
  const EkfUpdateResult pose = ekf_.update_pose(z.p_W_m, z.q_WB);
  const EkfUpdateResult twist = ekf_.update_twist(z.v_B_m_s, z.w_B_rad_s);
  return pose == EkfUpdateResult::kAccepted && twist == EkfUpdateResult::kAccepted;
}

bool EkfObserver::update_with_age(const RigidBodyState& z, double age_s) noexcept {
  if (!(age_s <= ekf_.params().max_measurement_age_s)) {  // also a NaN age
    ++late_;
    return false;
  }
  return update(z);
}

}  // namespace omav
