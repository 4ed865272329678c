#pragma once
// The constant allocation matrix A of paper eq. (6), w_B = A X, from a PlatformGeometry.
//
// Column layout of X (per tilt unit i, in unit order): a free unit contributes two columns,
//   f_l,i  — unit thrust along the lateral direction l_i = e_i × d0_i  (d0_i: thrust at α=0)
//   f_v,i  — unit thrust along d0_i
// so that the unit force is f_l,i l_i + f_v,i d0_i and α_i = atan2(f_l,i, f_v,i) (eq. 7).
// A tilt-locked unit contributes one column: its thrust along the locked direction.
// X is in newtons (total thrust of the unit's rotors); the paper writes it as sin(α)ω², which
// hides the thrust coefficient: here per-rotor thrust is k_f ω² (see allocator.hpp).
//
// The torque rows include the rotors' reaction torque −s_j k_m ω_j² d_i, which is linear in
// the unit thrust when the unit's thrust is shared equally: κ_i = −(k_m/k_f) Σ_j s_j / n_i.
#include <Eigen/Core>

#include "core/allocation/platform_geometry.hpp"

namespace omav {

inline constexpr int kMaxAllocColumns = 2 * kMaxTiltUnits;

using AllocMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxAllocColumns>;
using AllocPinv = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxAllocColumns, 6>;
using AllocVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAllocColumns, 1>;

/// Unit thrust direction at tilt angle α: R(e_i, α) d0_i = cos α d0_i + sin α (e_i × d0_i).
Vec3 unit_thrust_direction(const TiltUnit& u, double alpha_rad) noexcept;

/// Reaction-torque factor κ_i (N·m per N of unit thrust), see the header comment.
double reaction_torque_factor(const TiltUnit& u, const RotorModel& rotor) noexcept;

/// Number of columns of A for this geometry.
int allocation_columns(const PlatformGeometry& g) noexcept;

/// Builds A (6 × allocation_columns). Start-up only.
AllocMatrix allocation_matrix(const PlatformGeometry& g);

}  // namespace omav
