#include "core/estimation/disturbance_observer.hpp"

#include <cmath>

namespace omav {

DisturbanceObserver::DisturbanceObserver(const RigidBodyParams& model,
                                         const DisturbanceEkfParams& params) noexcept
    : ekf_(model, params) {}

void DisturbanceObserver::reset() noexcept {
  initialised_ = false;
  have_step_ = false;
  have_seq_ = false;
}

void DisturbanceObserver::step(double t_s, const Wrench& w_cmd_B) noexcept {
  if (!std::isfinite(t_s)) return;
  if (initialised_ && have_step_) {
    const double dt = t_s - t_last_s_;
    if (dt > 0.0) ekf_.predict(w_held_, dt);
  }
  if (!have_step_ || t_s > t_last_s_) t_last_s_ = t_s;
  have_step_ = true;
  w_held_ = w_cmd_B;
}

void DisturbanceObserver::on_measurement(const RigidBodyState& z, double stamp_s,
                                         std::uint32_t seq, bool valid) noexcept {
  if (have_seq_ && seq == last_seq_) {
    ++counters_.samples_repeated;
    return;
  }
  have_seq_ = true;
  last_seq_ = seq;
  if (!valid) {
    ++counters_.samples_invalid;
    return;
  }
  if (have_step_ && !(t_last_s_ - stamp_s <= ekf_.params().max_measurement_age_s)) {
    ++counters_.samples_late;  // also catches a NaN stamp
    return;
  }
  if (!initialised_) {
    if (!z.packed().allFinite()) {
      ++counters_.samples_invalid;
      return;
    }
    ekf_.reset(z);
    initialised_ = true;
    return;
  }
  ++counters_.samples_fused;
  ekf_.update_pose(z.p_W_m, z.q_WB);
  ekf_.update_twist(z.v_B_m_s, z.w_B_rad_s);
}

}  // namespace omav
