#pragma once
// A reference whose position and ZYX Euler angles are each a sinusoid of the path phase s(t):
//   p_k = offset_k + A_k sin(2π s / P_k),   η_k = offset_k + A_k sin(2π s / P_k)
// with s(t) from phase_ramp (starts from hover). Presets (config): the paper's figure eight
// (x = 1.0 sin(2πs/10), y = 0.5 sin(4πs/10), z = 1, roll/pitch/yaw sinusoids), its fast
// variant, pure translation at constant attitude (paper Fig. 9-10), hover (all amplitudes 0).
// q = Rz(ψ) Ry(θ) Rx(φ); ω_B = 2 Im(q⁻¹ ⊗ q̇) and its derivatives come from Taylor jets, so
// they are consistent with q by construction.
#include "core/reference/reference.hpp"

namespace omav {

struct HarmonicAxis {
  double offset{0.0};
  double amplitude{0.0};
  double period_s{1.0};   // period in units of the phase s (seconds at full speed)
};

struct HarmonicReferenceParams {
  double ramp_s{3.0};
  HarmonicAxis position_m[3];        // x, y, z (world)
  HarmonicAxis euler_rad[3];         // yaw, pitch, roll (ZYX)
};

class HarmonicReference final : public Reference {
 public:
  explicit HarmonicReference(const HarmonicReferenceParams& p, const char* name = "harmonic")
      : p_(p), name_(name) {}
  ReferencePoint evaluate(double t_s) const noexcept override;
  const char* name() const noexcept override { return name_; }
  const HarmonicReferenceParams& params() const noexcept { return p_; }

 private:
  HarmonicReferenceParams p_;
  const char* name_;
};

}  // namespace omav
