#pragma once
// Instantaneous allocation of actuator commands, paper eq. (6)-(8):
//   X = A⁺ w                         (7)   A⁺ computed once at start-up (SVD)
//   α_i = atan2(f_l,i, f_v,i)        (7)   continuous: the equivalent angle nearest α_i,prev
//   T_i = √(f_l,i² + f_v,i²),  ω_ij = √(T_i / (n_i k_f))   (eq. 7 corrected: the paper drops
//                                    the square of the force sum and the thrust coefficient)
//   Ẋ = A⁺ ẇ,  α̇_i = (ḟ_l f_v − f_l ḟ_v) / (f_l² + f_v²)   (8), for logging
// A wrench that would drive a rotor past its speed limit is scaled down as a whole, so its
// direction is preserved; the result reports it. A unit with (near-)zero thrust keeps its
// previous tilt angle. allocate() is noexcept, allocation-free and real-time safe.
// AllocationMethod::kMinPower replaces X = A⁺ w by A⁺ w + N z, z moving each tick towards the
// minimum of rotor shaft power over the null space of A (min_power_allocation.hpp); the
// pseudo-inverse stays the default, the fallback and the comparison.
#include <array>
#include <cstdint>
#include <optional>

#include "core/allocation/allocation_matrix.hpp"
#include "core/allocation/min_power_allocation.hpp"
#include "core/model/rigid_body.hpp"

namespace omav {

struct AllocationResult {
  std::array<double, kMaxTiltUnits> tilt_rad{};            // α_i, continuous (no 2π jumps)
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s{};     // α̇_i from eq. (8)
  std::array<double, kMaxTiltUnits> unit_thrust_N{};       // T_i
  std::array<double, kMaxRotors> rotor_speed_rad_s{};      // ω_ij, unit-major
  Wrench wrench_achieved;                                  // A X after scaling
  double scale{1.0};            // 1 when feasible; < 1 when the wrench was scaled down
  bool saturated{false};        // a rotor hit its maximum speed (wrench scaled)
  bool below_idle{false};       // a rotor was raised to its idle speed (wrench not exact)
  double rotor_power_W{0.0};    // Σ k_m ω³: shaft power of the commanded rotor speeds
};

enum class AllocationMethod : std::uint8_t {
  kPseudoInverse = 0,  // eq. (7): X = A⁺ w, minimum Σ T_i²
  kMinPower = 1,       // X = A⁺ w + N z, minimum Σ P_i (min_power_allocation.hpp)
};

struct AllocationParams {
  AllocationMethod method{AllocationMethod::kPseudoInverse};
  MinPowerParams min_power;
};

class Allocator {
 public:
  /// Start-up: builds A and A⁺. Throws std::invalid_argument if rank(A) < 6.
  explicit Allocator(const PlatformGeometry& geometry);
  /// Start-up with a method. Throws std::invalid_argument on bad parameters.
  Allocator(const PlatformGeometry& geometry, const AllocationParams& params);

  /// Real-time: allocate the wrench w (and its rate wdot, for eq. 8). noexcept, no heap.
  /// Non-finite input is rejected: returns false and leaves `out` at the previous command.
  bool allocate(const Wrench& w, const Vec6& wdot, AllocationResult& out) noexcept;

  /// Reset the tilt-continuity memory (e.g. to the measured servo angles before arming).
  void set_previous_tilt(const std::array<double, kMaxTiltUnits>& tilt_rad) noexcept;

  AllocationMethod method() const noexcept { return method_; }
  /// The min-power stage (nullptr with the pseudo-inverse).
  const MinPowerAllocation* min_power() const noexcept { return min_power_ ? &*min_power_ : nullptr; }
  /// Ticks the min-power stage fell back to the pseudo-inverse (non-finite, or saturated).
  std::uint64_t min_power_fallbacks() const noexcept { return min_power_fallbacks_; }

  const AllocMatrix& A() const noexcept { return A_; }
  const AllocPinv& A_pinv() const noexcept { return A_pinv_; }
  const PlatformGeometry& geometry() const noexcept { return g_; }
  /// Smallest singular value of A (conditioning of the platform).
  double min_singular_value() const noexcept { return sigma_min_; }
  /// Wrench produced by given tilt angles and rotor speeds through the geometry (forward model).
  static Wrench forward(const PlatformGeometry& g, const double* tilt_rad,
                        const double* rotor_speed_rad_s) noexcept;

  /// Unit thrust below which the tilt angle is held [N].
  static constexpr double kHoldThrust_N = 1e-3;

 private:
  double saturation_scale(const AllocVector& X) const noexcept;  // ≤ 1: keeps every unit ≤ max
  PlatformGeometry g_;
  AllocMatrix A_;
  AllocPinv A_pinv_;
  double sigma_min_{0.0};
  double unit_thrust_max_N_[kMaxTiltUnits]{};
  std::array<double, kMaxTiltUnits> prev_tilt_rad_{};
  AllocationMethod method_{AllocationMethod::kPseudoInverse};
  std::optional<MinPowerAllocation> min_power_;
  std::uint64_t min_power_fallbacks_{0};
};

}  // namespace omav
