#include "core/nmpc/care.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace omav::nmpc {

using Eigen::MatrixXd;

MatrixXd care_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                       const MatrixXd& R, const MatrixXd& P) {
  const MatrixXd G = B * R.llt().solve(B.transpose());
  return A.transpose() * P + P * A - P * G * P + Q;
}

namespace {

// Solve Aᵀ X + X A = −C by the Kronecker form (n² unknowns; n ≤ ~30 here).
MatrixXd lyapunov(const MatrixXd& A, const MatrixXd& C) {
  const Eigen::Index n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd K = MatrixXd::Zero(n * n, n * n);
  // vec(AᵀX) = (I ⊗ Aᵀ) vec X, vec(XA) = (Aᵀ ⊗ I) vec X.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      K.block(i * n, j * n, n, n) += A(j, i) * I;
      if (i == j) K.block(i * n, j * n, n, n) += A.transpose();
    }
  const Eigen::VectorXd c = -Eigen::Map<const Eigen::VectorXd>(C.data(), n * n);
  const Eigen::VectorXd x = K.partialPivLu().solve(c);
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

}  // namespace

CareResult solve_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                      const MatrixXd& R) {
  const Eigen::Index n = A.rows();
  const MatrixXd G = B * R.llt().solve(B.transpose());
  MatrixXd Z(2 * n, 2 * n);
  Z << A, -G, -Q, -A.transpose();
  // Matrix sign function by the scaled Newton iteration Z ← (Z/c + c Z⁻¹)/2.
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<MatrixXd> lu(Z);
    const MatrixXd Zi = lu.inverse();
    const double det_abs = std::fabs(lu.determinant());
    double c = 1.0;
    if (std::isfinite(det_abs) && det_abs > 0.0)
      c = std::pow(det_abs, 1.0 / static_cast<double>(2 * n));
    const MatrixXd Zn = 0.5 * (Z / c + c * Zi);
    const double change = (Zn - Z).norm() / Zn.norm();
    Z = Zn;
    if (change < 1e-13) break;
  }
  // sign(H)·[I; P] = −[I; P]  ⇒  [W12; W22 + I] P = −[W11 + I; W21].
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << -(Z.topLeftCorner(n, n) + MatrixXd::Identity(n, n)), -Z.bottomLeftCorner(n, n);
  MatrixXd P = lhs.colPivHouseholderQr().solve(rhs);
  P = 0.5 * (P + P.transpose());
  // Newton-Kleinman refinement: K = R⁻¹BᵀP, (A − BK)ᵀX + X(A − BK) = −(Q + KᵀRK).
  const auto Rllt = R.llt();
  for (int it = 0; it < 3; ++it) {
    const MatrixXd K = Rllt.solve(B.transpose() * P);
    const MatrixXd Acl = A - B * K;
    P = lyapunov(Acl, Q + K.transpose() * R * K);
  }
  CareResult res;
  res.P = P;
  const double qn = Q.norm() > 0.0 ? Q.norm() : 1.0;
  res.relative_residual = care_residual(A, B, Q, R, P).norm() / qn;
  res.ok = P.allFinite() && res.relative_residual < 1e-8;
  return res;
}

}  // namespace omav::nmpc
