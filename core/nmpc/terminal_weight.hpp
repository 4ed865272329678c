#pragma once
// Terminal weight Q_N of eq. (11): the CARE at hover, posed on the 18-dimensional error state
// e = h of eq. (12) (3-dimensional attitude error q_err instead of the 4 quaternion numbers),
// then used as ‖h(x_N)‖²_{Q_N}, i.e. mapped back to the 19 states through ∂h/∂x.
// Start-up only (allocates).
#include <Eigen/Core>

#include "core/nmpc/nmpc_model.hpp"
#include "core/nmpc/nmpc_params.hpp"

namespace omav::nmpc {

using MatH = Eigen::Matrix<double, kNh, kNh>;
using MatHU = Eigen::Matrix<double, kNh, kNu>;

/// Linearisation of ė (e = h) at hover, q = q_r = 1, v = ω = 0, f = m g e_z:
///   ė_f = u_f, ė_τ = u_τ, ė_p = e_v, ė_v = e_f/m − 2 g [e_z]× e_q,
///   ė_q = ½ e_ω, ė_ω = J⁻¹ e_τ.
void hover_error_dynamics(const RigidBodyParams& rb, MatH& A, MatHU& B);

/// Stage weights as matrices: W = diag(Q) (18), Wu = diag(R) (6).
VecH stage_weight_diag(const NmpcParams& p);
VecU input_weight_diag(const NmpcParams& p);

struct TerminalWeight {
  MatH Q_N;                  // weight on h(x_N) in the units of the sum of eq. (11)
  MatH P_care;               // CARE solution (continuous-time cost-to-go)
  double relative_residual;  // of the CARE
  bool ok;
};

/// Q_N = P/Δt: the continuous cost-to-go ∫(eᵀQe + uᵀRu)dt expressed in the units of the
/// stage sum Σ(‖h‖²_Q + ‖u‖²_R), which samples that integral once per Δt.
TerminalWeight terminal_weight(const RigidBodyParams& rb, const NmpcParams& p);

}  // namespace omav::nmpc
