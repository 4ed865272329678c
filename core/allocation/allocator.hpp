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
#include <array>

#include "core/allocation/allocation_matrix.hpp"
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
};

class Allocator {
 public:
  /// Start-up: builds A and A⁺. Throws std::invalid_argument if rank(A) < 6.
  explicit Allocator(const PlatformGeometry& geometry);

  /// Real-time: allocate the wrench w (and its rate wdot, for eq. 8). noexcept, no heap.
  /// Non-finite input is rejected: returns false and leaves `out` at the previous command.
  bool allocate(const Wrench& w, const Vec6& wdot, AllocationResult& out) noexcept;

  /// Reset the tilt-continuity memory (e.g. to the measured servo angles before arming).
  void set_previous_tilt(const std::array<double, kMaxTiltUnits>& tilt_rad) noexcept;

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
  PlatformGeometry g_;
  AllocMatrix A_;
  AllocPinv A_pinv_;
  double sigma_min_{0.0};
  double unit_thrust_max_N_[kMaxTiltUnits]{};
  std::array<double, kMaxTiltUnits> prev_tilt_rad_{};
};

}  // namespace omav
