#pragma once
// Box limits on the body wrench (paper eq. 15 and its torque counterpart), per axis.
#include "core/model/rigid_body.hpp"

namespace omav {

struct WrenchLimits {
  Vec3 f_max_B_N{Vec3::Constant(60.0)};
  Vec3 tau_max_B_Nm{Vec3::Constant(5.0)};

  /// Component-wise clamp; returns true if anything was clipped.
  bool clamp(Wrench& w) const noexcept {
    const Vec3 f = w.f_B_N.cwiseMax(-f_max_B_N).cwiseMin(f_max_B_N);
    const Vec3 t = w.tau_B_Nm.cwiseMax(-tau_max_B_Nm).cwiseMin(tau_max_B_Nm);
    const bool clipped = (f != w.f_B_N) || (t != w.tau_B_Nm);
    w.f_B_N = f;
    w.tau_B_Nm = t;
    return clipped;
  }
};

}  // namespace omav
