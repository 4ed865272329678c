#pragma once
// Position and attitude steps from a hover pose: at t_step the position jumps by Δp and the
// attitude by a ZYX rotation. Between steps all derivatives are zero (a step is not smooth;
// it tests the controller's transient and its constraints, not tracking).
#include "core/reference/reference.hpp"

namespace omav {

struct StepReferenceParams {
  Vec3 start_p_W_m{0.0, 0.0, 1.0};
  double position_step_time_s{1.0};
  Vec3 position_step_m{0.5, 0.0, 0.0};
  double attitude_step_time_s{4.0};
  Vec3 attitude_step_euler_rad{0.3, 0.0, 0.0};   // yaw, pitch, roll
};

class StepReference final : public Reference {
 public:
  explicit StepReference(const StepReferenceParams& p) : p_(p) {}
  ReferencePoint evaluate(double t_s) const noexcept override {
    ReferencePoint r;
    r.p_W_m = p_.start_p_W_m + (t_s >= p_.position_step_time_s ? p_.position_step_m : Vec3::Zero());
    if (t_s >= p_.attitude_step_time_s)
      r.q_WB = quat_from_euler_zyx(p_.attitude_step_euler_rad(0), p_.attitude_step_euler_rad(1),
                                   p_.attitude_step_euler_rad(2));
    return r;
  }
  const char* name() const noexcept override { return "step"; }

 private:
  StepReferenceParams p_;
};

}  // namespace omav
