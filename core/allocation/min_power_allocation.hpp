#pragma once
// Minimum-power allocation over the null space of A (issue 16, item 4; docs/allocation.md).
//
// Every X = A⁺w + N z (N: an orthonormal basis of null(A), m × (m − 6)) produces the same
// wrench w = A X (eq. 6); the pseudo-inverse (eq. 7) picks z = 0, the minimum of Σ T_i².
// What a battery pays for is shaft power: a rotor at speed ω turns against its reaction
// torque k_m ω², so P = k_m ω³, and with ω = √(T_i / (n_i k_f)) (allocator.hpp) a unit of
// n_i rotors draws
//   P_i = n_i k_m (T_i / (n_i k_f))^{3/2} = k_m k_f^{-3/2} · n_i^{-1/2} · T_i^{3/2}.
// So the allocation minimises, over z,
//   J(z) = Σ_i n_i^{-1/2} ψ(X_i)  +  ρ/2 Σ_i [max(0, ‖X_i‖ − T_hi,i)² + max(0, T_lo,i − ‖X_i‖)²]
//                                                          (power, thrust cap, thrust floor)
//   ψ(x) = (‖x‖² + ε²)^{3/4}      (T^{3/2}, smoothed at zero thrust where its curvature is infinite)
// (for a tilt-locked unit X_i is its scalar thrust and a negative thrust is penalised like
// one above the cap). The floor T_lo,i keeps a free unit loaded: unloaded, the power optimum
// leaves a unit that cannot help (e.g. the x-arm units at 90° of pitch) near zero thrust,
// where its tilt angle is undefined and jumps faster than a servo turns (the vehicle was lost
// in hover-90 without it). Without the floor J is strictly convex in X, hence in z; the floor
// makes it non-convex near zero thrust, handled by Newton with its Gauss-Newton part.
// Σ ω² (= Σ T_i / k_f) was not chosen: it is a sum of norms, minimised on faces where the
// optimum jumps between units as w moves, and it is not the power (docs/allocation.md has
// both measured).
//
// Real time: each tick starts from the previous z (warm start), takes a fixed number of
// damped Newton steps in z (Hessian Nᵀ ∇²J N, k × k with k ≤ 10, Armijo backtracking), then
// limits how far z moved since the previous tick: the tilt change the null-space motion
// alone causes, δα_i = (f_v δf_l − f_l δf_v) / T_i², is kept below
// null_tilt_rate_fraction · α̇_max · dt, so the servos keep the rest of their rate for
// following the wrench. noexcept, no heap; a non-finite result falls back to z = 0 (the
// pseudo-inverse) and is counted.
#include <cstdint>

#include <Eigen/Core>

#include "core/allocation/allocation_matrix.hpp"

namespace omav {

inline constexpr int kMaxNullDim = kMaxAllocColumns - 6;

using NullBasis = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAllocColumns, kMaxNullDim>;
using NullVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxNullDim, 1>;
using NullSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxNullDim, kMaxNullDim>;
using AllocSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAllocColumns, kMaxAllocColumns>;

struct MinPowerParams {
  int newton_iterations{3};             // per tick, from the previous tick's z
  double smoothing_N{0.05};             // ε of ψ [N]
  double thrust_cap_fraction{0.95};     // T_hi,i = fraction · the unit's maximum thrust
  double thrust_floor_fraction{0.1};    // T_lo,i: below it a free unit's tilt is ill-defined
                                        // (each tick at most half the mean unit thrust of A⁺w)
  double cap_penalty_1_N{100.0};        // ρ [1/N]: J's units are N^{3/2}
  double null_tilt_rate_fraction{0.5};  // of α̇_max · dt the null-space motion may use per tick
  double period_s{0.005};               // the allocation period dt [s]
};

class MinPowerAllocation {
 public:
  /// Start-up: N from the SVD of A. Throws std::invalid_argument on bad parameters.
  MinPowerAllocation(const PlatformGeometry& g, const AllocMatrix& A, const MinPowerParams& p);

  /// Real time: X = X0 + N z with z one tick closer to the minimum of J (X0 = A⁺ w).
  /// Returns false (X = X0, z reset to 0, counted) if the result is not finite.
  /// z_step: N (z − z_prev), the null-space change this tick (for the rate of eq. 8).
  bool solve(const AllocVector& X0, AllocVector& X, AllocVector& z_step) noexcept;

  /// Back to the pseudo-inverse (z = 0), e.g. on arming.
  void reset() noexcept { z_.setZero(); }

  /// J at X, with its gradient and Hessian in X when asked (tests: finite differences).
  double objective(const AllocVector& X, AllocVector* grad, AllocSquare* hess) const noexcept;
  /// Tests: objective()'s Hessian with the floor's exact (indefinite) term instead of Newton's.
  void set_exact_hessian(bool exact) noexcept { hess_exact_ = exact; }

  const NullBasis& N() const noexcept { return N_; }
  const NullVector& z() const noexcept { return z_; }
  int null_dim() const noexcept { return static_cast<int>(N_.cols()); }
  std::uint64_t fallbacks() const noexcept { return fallbacks_; }
  std::uint64_t rate_limited_ticks() const noexcept { return rate_limited_; }
  const MinPowerParams& params() const noexcept { return p_; }

 private:
  PlatformGeometry g_;
  MinPowerParams p_;
  NullBasis N_;
  NullVector z_;
  double weight_[kMaxTiltUnits]{};     // n_i^{-1/2}
  double cap_N_[kMaxTiltUnits]{};      // T_hi,i
  double floor_N_[kMaxTiltUnits]{};    // T_lo,i as configured
  double floor_now_N_[kMaxTiltUnits]{}; // this tick's: min(T_lo,i, mean unit thrust of A⁺w / 2)
  bool hess_exact_{false};
  int col_[kMaxTiltUnits]{};           // first column of unit i in X
  std::uint64_t fallbacks_{0};
  std::uint64_t rate_limited_{0};
};

}  // namespace omav
