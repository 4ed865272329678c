#pragma once
// Explicit RK4 with sub-steps over one shooting interval, with the exact derivatives of the
// discrete map (internal differentiation: the variational equation is propagated through
// the same RK4 stages, so A = ∂x⁺/∂x and B = ∂x⁺/∂u are the derivatives of what is
// integrated, not of the ODE). The input u (the wrench rate) is held over the interval, so
// the wrench states are integrated exactly. The quaternion is not renormalised inside the
// map (the derivatives stay exact); the solver renormalises its nodes.
// noexcept, allocation-free, real-time safe.
#include "core/nmpc/nmpc_model.hpp"

namespace omav::nmpc {

/// x(t + dt) from x with u held, `substeps` RK4 steps.
inline VecX rk4_integrate(const ModelParams& P, const VecX& x, const VecU& u, double dt,
                          int substeps) noexcept {
  const double h = dt / substeps;
  VecX y = x;
  for (int s = 0; s < substeps; ++s) {
    const VecX k1 = model_derivative(P, y, u);
    const VecX k2 = model_derivative(P, y + 0.5 * h * k1, u);
    const VecX k3 = model_derivative(P, y + 0.5 * h * k2, u);
    const VecX k4 = model_derivative(P, y + h * k3, u);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return y;
}

/// Scratch for rk4_integrate_sens (keeps ~10 kB of matrices off the caller's stack frame).
struct Rk4Workspace {
  MatSens S, Sk, K1, K2, K3, K4;
};

/// x⁺ = φ(x, u) and its Jacobians A = ∂φ/∂x (19×19), B = ∂φ/∂u (19×6).
inline void rk4_integrate_sens(const ModelParams& P, const VecX& x, const VecU& u, double dt,
                               int substeps, VecX& x_next, MatXX& A, MatXU& B,
                               Rk4Workspace& ws) noexcept {
  const double h = dt / substeps;
  VecX y = x;
  ws.S.setZero();
  ws.S.leftCols<kNx>().setIdentity();
  VecX k1, k2, k3, k4;
  for (int s = 0; s < substeps; ++s) {
    model_derivative_sens(P, y, u, ws.S, k1, ws.K1);
    ws.Sk = ws.S + 0.5 * h * ws.K1;
    model_derivative_sens(P, y + 0.5 * h * k1, u, ws.Sk, k2, ws.K2);
    ws.Sk = ws.S + 0.5 * h * ws.K2;
    model_derivative_sens(P, y + 0.5 * h * k2, u, ws.Sk, k3, ws.K3);
    ws.Sk = ws.S + h * ws.K3;
    model_derivative_sens(P, y + h * k3, u, ws.Sk, k4, ws.K4);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    ws.S += (h / 6.0) * (ws.K1 + 2.0 * ws.K2 + 2.0 * ws.K3 + ws.K4);
  }
  x_next = y;
  A = ws.S.leftCols<kNx>();
  B = ws.S.rightCols<kNu>();
}

}  // namespace omav::nmpc
