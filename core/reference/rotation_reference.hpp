#pragma once
// Hover in place while the attitude turns once about a fixed body axis: the omnidirectional
// manoeuvres of issue 16 (`flip`: 360° about a horizontal axis; `hover-90`: 90° of pitch, then
// held). Valid at any attitude (no Euler angles anywhere):
//   q_WB(t) = q0 ⊗ Exp(θ(t) a),   θ(t) = Θ σ(x),  x = (t − t0)/T clamped to [0, 1],
//   σ(x) = 35x⁴ − 84x⁵ + 70x⁶ − 20x⁷   (σ(0) = 0, σ(1) = 1, σ', σ'', σ''' zero at both ends),
// so q is C³ in time and, the axis a being fixed in the body, ω_B = a θ̇, ω̇_B = a θ̈,
// ω̈_B = a θ⃛ exactly. Peaks: θ̇ = 2.1875 Θ/T at x = ½, |θ̈| ≤ 7.5132 Θ/T².
// Position: constant (all its derivatives zero). evaluate() is noexcept and allocation-free.
#include "core/reference/reference.hpp"
#include "core/reference/taylor_jet.hpp"

namespace omav {

struct RotationReferenceParams {
  Vec3 p_W_m{0.0, 0.0, 1.0};        // hover position
  Quat q0_WB{Quat::Identity()};     // attitude before the rotation
  Vec3 axis_B{0.0, 1.0, 0.0};       // unit rotation axis in the body frame (after q0)
  double angle_rad{0.0};            // Θ: total rotation (2π: a flip)
  double start_s{1.0};              // t0
  double rotation_time_s{4.0};      // T > 0
};

/// θ(t) of the header as a jet of order 3 (θ, θ̇, θ̈/2, θ⃛/6).
Jet<3> rotation_angle(const RotationReferenceParams& p, double t_s) noexcept;

class RotationReference final : public Reference {
 public:
  explicit RotationReference(const RotationReferenceParams& p, const char* name = "rotation")
      : p_(p), name_(name) {
    p_.axis_B.normalize();
    p_.q0_WB.normalize();
  }
  ReferencePoint evaluate(double t_s) const noexcept override;
  const char* name() const noexcept override { return name_; }
  const RotationReferenceParams& params() const noexcept { return p_; }

 private:
  RotationReferenceParams p_;
  const char* name_;
};

}  // namespace omav
