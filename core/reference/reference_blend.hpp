#pragma once
// A smooth correction that joins a "from" sample (the reference in use at the switch time
// t_s, not necessarily at rest) onto a base reference, and the search for the shortest such
// join inside the NMPC bounds. The go-to, the switch to a new trajectory, takeoff and land
// are all "base reference + this correction".
//
// Position (world): p(t) = p_b(t) + δ(τ), τ = t − t_s, δ the degree-7 polynomial of
//   core/reference/septic_decay.hpp from δ⁽ᵏ⁾(0) = p_from⁽ᵏ⁾ − p_b⁽ᵏ⁾(t_s), k = 0..3, to
//   δ = δ̇ = δ̈ = δ⃛ = 0 at τ = T. So p, v, a, j equal "from" at t_s and the base from t_s+T.
// Attitude: q(t) = q_b(t) ⊗ E(τ), E = exp(ψ/2), ψ a rotation vector in the base's body frame
//   (the chart at the base attitude), again a degree-7 polynomial per axis ending at zero
//   with zero derivatives. The body rate follows from q⁻¹q̇ = E⁻¹(q_b⁻¹q̇_b)E + E⁻¹Ė:
//     ω = Rᵀ(E) ω_b + ω_E,   ω_E = 2 Im(E* ⊗ Ė) = J_r(ψ) ψ̇,
//   computed with Taylor jets (ω_b's jet is [ω_b, ω̇_b, ω̈_b/2]), so ω, ω̇, ω̈ are exact
//   derivatives of q(t) (core/reference/jet_rotation.hpp).
//   Start values: ψ(0) = log(q_b⁻¹(t_s) ⊗ q_from) (|ψ(0)| ≤ π). ω is affine in ψ̇ with the
//   matrix J_r(ψ(0)) (invertible for |ψ| < 2π); ω̇ is affine in ψ̈ and ω̈ in ψ⃛ with the same
//   matrix once the lower derivatives are fixed. So ψ̇(0), ψ̈(0), ψ⃛(0) follow from three
//   3×3 solves that match ω_from, ω̇_from, ω̈_from exactly (J_r itself is read off the jet
//   map, column by column, so no closed form of it is needed).
// At t_s every value and derivative in the ReferencePoint equals "from", so the feed-forward
// wrench and its rate (core/reference/wrench_demand.hpp) do not jump; from t_s+T on the
// result is the base exactly. Before t_s it is the sample at t_s.
//
// Duration (plan_blend): the smallest T in [min_duration_s, max_duration_s] for which every
// sample t_s + kT/kPlanSamples, k = 0..kPlanSamples, needs a wrench and wrench rate inside
// margin × NMPC bounds (rate_margin for the rates); a component is allowed 1.2 × what the
// "from" sample itself needs if that is more, up to the unscaled bound (a plan need not be
// gentler than the reference in use). Search: doubling from T_min (the last step clamped to T_max) to the
// first feasible T (none up to T_max: refused), then kPlanBisections bisections between the
// last infeasible and the first feasible T (resolution 2⁻¹⁰ of the bracket, ≤ 0.1 % of T).
// (T_max is not tried first: with a moving start a long blend can be worse than a short one,
// the start rate integrating into a large excursion.) Bounded compute:
// at most (1 + ⌈log2(T_max/T_min)⌉ + kPlanBisections) × (kPlanSamples + 1) reference
// evaluations, plus one more scan of kPlanSamples + 1 when extra_check_until_s is given:
// ≤ kPlanMaxEvaluations (= 28 × 129 = 3612) for any accepted parameters.
// If feasibility is not monotonic in T (possible with a moving start), the result is the
// bracket's boundary, feasible but not necessarily the global minimum.
// All noexcept, no heap: callable from the real-time threads, once per command.
#include "core/model/rigid_body.hpp"
#include "core/reference/reference.hpp"
#include "core/reference/reference_plan_params.hpp"
#include "core/reference/septic_decay.hpp"
#include "core/reference/wrench_demand.hpp"

namespace omav {

inline constexpr int kPlanSamples = 128;
inline constexpr int kPlanBisections = 10;
inline constexpr int kPlanMaxDoublings = 16;  // max_duration_s ≤ 2^16 · min_duration_s
inline constexpr int kPlanMaxEvaluations =
    (2 + kPlanMaxDoublings + kPlanBisections) * (kPlanSamples + 1);
/// Largest rotation-vector correction a plan may use (the exp series is exact to 3π).
inline constexpr double kMaxCorrectionAngle_rad = 2.0 * 3.14159265358979323846;

class ReferenceBlend {
 public:
  /// The correction that takes `base_at_ts` (the base evaluated at t_s) to `from` at t_s and
  /// decays to zero at t_s + blend_s (blend_s > 0).
  void init(const ReferencePoint& from, const ReferencePoint& base_at_ts, double t_s,
            double blend_s) noexcept;
  /// The blended sample at t from the base's sample at t (t < t_s: pass the base at t_s).
  ReferencePoint apply(const ReferencePoint& base_at_t, double t_s) const noexcept;
  /// The blended reference at t: base + correction (t < t_s: its sample at t_s).
  ReferencePoint evaluate(const Reference& base, double t_s) const noexcept;
  /// |ψ| of the attitude correction at t (rad).
  double correction_angle_rad(double t_s) const noexcept;
  double start_s() const noexcept { return t_s_; }
  double end_s() const noexcept { return t_s_ + dp_.duration_s(); }

 private:
  double t_s_{0.0};
  SepticDecay3 dp_;   // δ, world frame (m)
  SepticDecay3 psi_;  // ψ, base body frame (rad)
};

enum class PlanStatus : std::uint8_t {
  kOk,
  kInfeasible,   // no duration up to max_duration_s inside margin × bounds: `worst` is the
                 // best candidate's worst sample (where and by how much)
  kBadInput,     // non-finite input, non-unit quaternion, or parameters out of range
};

const char* plan_status_name(PlanStatus s) noexcept;

struct ReferencePlan {
  PlanStatus status{PlanStatus::kBadInput};
  double duration_s{0.0};  // the blend (go-to) duration chosen; infeasible: max_duration_s
  BoundUse worst;          // worst sample of the chosen (infeasible: the least bad tried)
                           // candidate, against margin × bounds (limit already scaled)
  int evaluations{0};      // reference evaluations spent (≤ kPlanMaxEvaluations)
  bool ok() const noexcept { return status == PlanStatus::kOk; }
};

/// Checks the parameters (margin in (0, 1], 0 < min ≤ max ≤ 2^16 min, all finite).
bool plan_params_valid(const ReferencePlanParams& pp) noexcept;

/// The shortest blend from `from` onto `base` at t_s inside pp.margin × `bounds` (the NMPC's
/// own bounds, unscaled). On kOk `out` holds it; otherwise `out` is left unchanged.
/// `extra_check_until_s` > t_s + T: the chosen blend's base is scanned on, over [t_s + T, that
/// time] (for bases that move by themselves, e.g. takeoff); outside the bounds there: kInfeasible.
ReferencePlan plan_blend(const Reference& base, const ReferencePoint& from, double t_s,
                         const RigidBodyParams& P, const WrenchBounds& bounds,
                         const ReferencePlanParams& pp, ReferenceBlend& out,
                         double extra_check_until_s = 0.0) noexcept;

/// True if every value of the sample is finite and |q| is within 1e-6 of 1.
bool reference_point_valid(const ReferencePoint& r) noexcept;

}  // namespace omav
