#pragma once
// A Reference through sampled 6-DoF points (t, p, q, optionally v, ω_B, a), e.g. a planner's
// trajectory read from a file (app/trajectory/trajectory_file.hpp, docs/trajectory-format.md).
//
// Capacity and memory: at most kCapacity = 8192 points (81.9 s at 100 Hz, 819 s at 10 Hz),
// stored inside the object (about 3.5 MB: construct it once at start-up, e.g. with
// std::make_unique, never on a thread stack; copying is disabled). assign() is noexcept,
// allocation-free and O(n), so a spare instance can be (re)filled on any thread while
// another one is being flown; evaluate() is noexcept, allocation-free and O(log n).
//
// Position (C³ in t). Each segment [t_i, t_{i+1}] is the septic Hermite polynomial that
// matches p, ṗ, p̈, p⃛ at both ends: with τ = (t − t_i)/h, h = t_{i+1} − t_i,
//   P(τ) = Σ_{k=0..7} c_k τ^k,  c_0..c_3 = p_i, h v_i, h² a_i / 2, h³ j_i / 6, and c_4..c_7
//   solve P(1) = p_{i+1}, P'(1) = h v_{i+1}, P''(1) = h² a_{i+1}, P'''(1) = h³ j_{i+1}:
//   [c_4..c_7] = M⁻¹ r, M = [[1,1,1,1],[4,5,6,7],[12,20,30,42],[24,60,120,210]],
//   M⁻¹ = [[35,−15,5/2,−1/6],[−84,39,−7,1/2],[70,−34,13/2,−1/2],[−20,10,−2,1/6]],
//   r the end conditions minus the contribution of c_0..c_3.
// Neighbouring segments share the knot values, so p, v, a and jerk are continuous (C³) and
// the curve passes exactly through every p_i. The knot derivatives come from the 5-point
// stencil around each knot (stencil_weights.hpp; one-sided at the ends): the derivatives of
// the degree-4 polynomial through the 5 nearest samples, errors O(h⁴) in v, O(h³) in a,
// O(h²) in jerk for a smooth trajectory. Given columns replace estimates: with v given,
// v_i is the given value and a_i, j_i are the stencil's first and second derivatives of the
// given v; with a given, a_i is the given value and j_i the stencil's derivative of the
// given a (v then from v if given, else from p). The curve's v (and a) at the knots then
// equal the given values exactly; between knots v = ṗ of the curve always (self-consistent).
//
// Rotation (C³ in t: q, ω, ω̇, ω̈ continuous). Each segment is a motion in the chart of its
// first knot: q(t) = q_i ⊗ Exp(φ(t)) (so3_chart.hpp), φ(t_i) = 0, φ(t_{i+1}) = Log(q_i⁻¹ q_{i+1}),
// φ a septic Hermite as above whose end derivatives are the chart derivatives (so3::chart_rates)
// of the knots' body rates ω, ω̇, ω̈. So both segments at a knot meet with the same q, ω, ω̇, ω̈,
// and ω_B = 2 Im(q⁻¹ ⊗ q̇), ω̇_B, ω̈_B are the exact derivatives of the q(t) returned
// (so3::body_rates). Knot body rates: with ω given, ω_i is the given value and ω̇_i, ω̈_i the
// stencil's derivatives of the given ω; else the stencil's derivatives of ψ_j = Log(q_i⁻¹ q_j)
// over the 5 nearest samples (ψ_i = 0) are the chart derivatives at the knot. Quaternion signs
// are made consecutive (q and −q are the same rotation): the returned q is continuous.
// Limit: a rotation of at most kMaxRotationStep_rad (36°) between consecutive points, so the
// 5-point stencil spans less than 180° (Log unambiguous).
//
// Outside [t_0, t_{n−1}] (and for a NaN time): before t_0 the first point's pose and after
// t_{n−1} the last point's pose, with zero v, a, jerk, ω, ω̇, ω̈ (a hold; a trajectory that
// does not start or end at rest is not continuous there). An instance with no valid points
// (never assigned, or the last assign() failed) evaluates to the origin at identity, at rest.
#include <array>
#include <cstddef>
#include <cstdint>

#include "core/reference/reference.hpp"

namespace omav {

/// One sampled point. v, ω, a are read only when SampleColumns says they are given.
struct TrajectorySample {
  double t_s{0.0};
  Vec3 p_W_m{Vec3::Zero()};
  Quat q_WB{Quat::Identity()};      // body → world, unit within kQuatNormTolerance
  Vec3 v_W_m_s{Vec3::Zero()};       // world
  Vec3 w_B_rad_s{Vec3::Zero()};     // body
  Vec3 a_W_m_s2{Vec3::Zero()};      // world
};

/// Which optional values of TrajectorySample are given (for all points).
struct SampleColumns {
  bool velocity{false};
  bool body_rate{false};
  bool acceleration{false};
};

enum class SampleError : std::uint8_t {
  kNone,
  kTooFewPoints,          // n < kMinPoints
  kTooManyPoints,         // n > kCapacity
  kNonFinite,             // a NaN or infinite value (time, position, quaternion, given column)
  kTimeNotIncreasing,     // t_i ≤ t_{i−1}
  kQuaternionNotUnit,     // | |q| − 1 | > kQuatNormTolerance
  kRotationStepTooLarge,  // more than kMaxRotationStep_rad between points i−1 and i
};
const char* to_string(SampleError e) noexcept;

struct AssignResult {
  SampleError error{SampleError::kNone};
  std::size_t index{0};  // the offending point (for kTooFewPoints/kTooManyPoints: n)
  bool ok() const noexcept { return error == SampleError::kNone; }
};

class SampledTrajectory final : public Reference {
 public:
  static constexpr std::size_t kCapacity = 8192;
  static constexpr std::size_t kMinPoints = 5;           // the derivative stencil
  static constexpr double kQuatNormTolerance = 1e-3;     // normalised within, refused beyond
  // 36° between consecutive points, so that the 5-point stencil spans less than 180° and
  // Log(q_i⁻¹ q_j) is unambiguous (at 0.1 s spacing: 6.3 rad/s).
  static constexpr double kMaxRotationStep_rad = 0.6283185307179586;  // π/5

  SampledTrajectory() noexcept = default;
  SampledTrajectory(const SampledTrajectory&) = delete;
  SampledTrajectory& operator=(const SampledTrajectory&) = delete;

  /// Builds the curve through points[0..n). noexcept, allocation-free, O(n). On failure the
  /// instance holds no points (valid() false) and the result names the first bad point.
  AssignResult assign(const TrajectorySample* points, std::size_t n, SampleColumns columns) noexcept;

  /// noexcept, allocation-free, O(log n); see the header comment for t outside [t_0, t_{n−1}].
  ReferencePoint evaluate(double t_s) const noexcept override;
  const char* name() const noexcept override { return "sampled"; }

  bool valid() const noexcept { return n_ >= kMinPoints; }
  std::size_t size() const noexcept { return n_; }
  double start_s() const noexcept { return n_ > 0 ? t_[0] : 0.0; }
  double end_s() const noexcept { return n_ > 0 ? t_[n_ - 1] : 0.0; }
  double knot_time_s(std::size_t i) const noexcept { return t_[i]; }

 private:
  static constexpr int kOrder = 8;  // septic: 8 coefficients
  struct Segment {
    double p[3][kOrder]{};    // position, coefficients in (t − t_i)^k
    double phi[3][kOrder]{};  // chart, coefficients in (t − t_i)^k
    double q0[4]{1.0, 0.0, 0.0, 0.0};  // chart base q_i (w x y z), sign-consecutive
  };
  ReferencePoint evaluate_segment(std::size_t i, double tau_s) const noexcept;

  std::array<double, kCapacity> t_{};
  std::array<Segment, kCapacity - 1> seg_{};
  ReferencePoint first_, last_;  // the holds outside the time range
  std::size_t n_{0};
};

}  // namespace omav
