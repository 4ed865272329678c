#pragma once
// Continuous algebraic Riccati equation  AᵀP + PA − PBR⁻¹BᵀP + Q = 0  (start-up only:
// allocates, not real-time). Used for the NMPC's terminal weight (paper section III-B:
// "Q_N is computed by solving the CARE"). Method: matrix sign function of the Hamiltonian
// [A −BR⁻¹Bᵀ; −Q −Aᵀ] with determinant scaling (Roberts 1971; Byers 1987), then
// Newton-Kleinman refinement steps (Kleinman 1968) with a Kronecker-form Lyapunov solve.
#include <Eigen/Core>

namespace omav::nmpc {

struct CareResult {
  Eigen::MatrixXd P;
  double relative_residual{0.0};  // ‖AᵀP + PA − PBR⁻¹BᵀP + Q‖_F / ‖Q‖_F
  bool ok{false};                 // converged, symmetric, finite
};

CareResult solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// The residual AᵀP + PA − PBR⁻¹BᵀP + Q.
Eigen::MatrixXd care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& P);

}  // namespace omav::nmpc
