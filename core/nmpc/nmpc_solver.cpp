#include "core/nmpc/nmpc_solver.hpp"

#include <cmath>

namespace omav::nmpc {

namespace {

void normalise_quaternion(VecX& x) noexcept {
  const double n = x.segment<4>(kQ).norm();
  if (n > 0.0 && std::isfinite(n)) x.segment<4>(kQ) /= n;
}

}  // namespace

template <int N, int NG>
NmpcSolver<N, NG>::NmpcSolver(const NmpcParams& p, const RigidBodyParams& rb)
    : params_(p), model_(ModelParams::from(rb)), terminal_(terminal_weight(rb, p)) {
  w_stage_ = stage_weight_diag(p);
  w_input_ = input_weight_diag(p);
  if (!p.terminal_care || !terminal_.ok) terminal_.Q_N = w_stage_.asDiagonal();
  qp::QpOptions o;
  o.max_iterations = p.qp_max_iterations;
  o.tol_stationarity = o.tol_equality = o.tol_complementarity = p.qp_tolerance;
  o.warm_start_min = p.qp_warm_start_min;
  o.warm_start_slack_min = p.qp_warm_start_slack_min;
  o.warm_start_near_min = p.qp_warm_start_near_min;
  deadline_.budget_us = p.qp_feedback_budget_us;
  ipm_.set_options(o);
  qp_.set_zero();
  for (auto& x : xs_) x = pack_state(hover_wrench(rb, Quat::Identity()), RigidBodyState{});
  for (auto& u : us_) u.setZero();
  sol_.valid = false;
}

template <int N, int NG>
void NmpcSolver<N, NG>::reset(double t0_s, const VecX& x0, const Reference& ref) noexcept {
  ref_ = &ref;
  t0_ = t0_s;
  for (auto& x : xs_) x = x0;
  for (auto& x : xs_) normalise_quaternion(x);
  for (auto& u : us_) u.setZero();
  sol_.valid = false;
  linearise();
}

template <int N, int NG>
void NmpcSolver<N, NG>::prepare(double t0_next_s, const Reference& ref) noexcept {
  ref_ = &ref;
  // Shift: node k of the new horizon is at t0_next + kΔt; interpolate the previous solution
  // (states linearly, inputs piecewise constant), hold the last node beyond its end.
  // In place is safe: new node k reads old nodes j ≥ k.
  double shift = (t0_next_s - t0_) / params_.dt_s;
  if (!(shift > 0.0)) shift = 0.0;
  for (int k = 0; k <= N; ++k) {
    const double s = shift + k;
    if (s >= N) {
      xs_[idx(k)] = xs_[idx(N)];
      if (k < N) us_[idx(k)] = us_[idx(N - 1)];
      continue;
    }
    const int j = static_cast<int>(std::floor(s));
    const double a = s - j;
    xs_[idx(k)] = (1.0 - a) * xs_[idx(j)] + a * xs_[idx(j + 1)];
    normalise_quaternion(xs_[idx(k)]);
    if (k < N) us_[idx(k)] = us_[idx(j)];
  }
  t0_ = t0_next_s;
  linearise();
}

template <int N, int NG>
void NmpcSolver<N, NG>::evaluate_reference() noexcept {
  for (int k = 0; k <= N; ++k) {
    NodeReference& n = nodes_[idx(k)];
    const ReferencePoint r = ref_->evaluate(t0_ + k * params_.dt_s);
    n.p_W = r.p_W_m;
    n.v_W = r.v_W_m_s;
    n.q = to_wxyz(r.q_WB.normalized());
    n.w_B = r.w_B_rad_s;
    n.wrench = wrench_feedforward(model_, r);
  }
  // u_ref: the feed-forward wrench's rate over each interval.
  for (int k = 0; k < N; ++k)
    nodes_[idx(k)].wrench_rate = (nodes_[idx(k + 1)].wrench - nodes_[idx(k)].wrench) / params_.dt_s;
  nodes_[idx(N)].wrench_rate = nodes_[idx(N - 1)].wrench_rate;
}

template <int N, int NG>
void NmpcSolver<N, NG>::linearise() noexcept {
  if (ref_ == nullptr) return;
  evaluate_reference();
  VecX x_next;
  for (int k = 0; k < N; ++k) {
    const auto i = idx(k);
    rk4_integrate_sens(model_, xs_[i], us_[i], params_.dt_s, params_.integrator_substeps, x_next,
                       qp_.A[i], qp_.B[i], rk4_);
    qp_.b[i] = x_next - xs_[i + 1];  // multiple-shooting gap
  }
  VecH h;
  MatHX Jh;
  for (int k = 0; k <= N; ++k) {
    const auto i = idx(k);
    stage_residual(xs_[i], nodes_[i], h, Jh);
    MatXX& Q = qp_.Q[i];
    if (k < N) {
      // Gauss-Newton Hessian JᵀWJ with J's sparsity: identity rows except v_W and q_err.
      Q.setZero();
      Q.diagonal().template segment<9>(kF) = w_stage_.template head<9>();  // f, τ, p
      Q.diagonal().template segment<3>(kW) = w_stage_.template tail<3>();  // ω
      const Eigen::Matrix<double, 3, 7> Jv = Jh.template block<3, 7>(9, kV);
      Q.template block<7, 7>(kV, kV).noalias() +=
          Jv.transpose() * w_stage_.template segment<3>(9).asDiagonal() * Jv;
      const Mat34 Jq = Jh.template block<3, 4>(12, kQ);
      Q.template block<4, 4>(kQ, kQ).noalias() +=
          Jq.transpose() * w_stage_.template segment<3>(12).asDiagonal() * Jq;
      qp_.q[i].noalias() = Jh.transpose() * w_stage_.cwiseProduct(h);
      // Input cost ‖u − u_ref‖²_R.
      qp_.R[i] = w_input_.asDiagonal();
      qp_.S[i].setZero();
      qp_.r[i] = w_input_.cwiseProduct(us_[i] - nodes_[i].wrench_rate);
      // Input bounds (eq. 14) in deviations.
      qp_.u_lb[i].template head<3>() = -params_.fdot_max_B_N_s - us_[i].template head<3>();
      qp_.u_ub[i].template head<3>() = params_.fdot_max_B_N_s - us_[i].template head<3>();
      qp_.u_lb[i].template tail<3>() = -params_.taudot_max_B_Nm_s - us_[i].template tail<3>();
      qp_.u_ub[i].template tail<3>() = params_.taudot_max_B_Nm_s - us_[i].template tail<3>();
    } else {
      const Eigen::Matrix<double, kNh, kNx> QJ = terminal_.Q_N * Jh;
      Q.noalias() = Jh.transpose() * QJ;
      qp_.q[i].noalias() = QJ.transpose() * h;
    }
    if (k > 0) {
      // Wrench bounds (eq. 15, per axis) in deviations; other states unbounded.
      qp_.x_lb[i].template segment<3>(kF) = params_.f_min_B_N - xs_[i].template segment<3>(kF);
      qp_.x_ub[i].template segment<3>(kF) = params_.f_max_B_N - xs_[i].template segment<3>(kF);
      qp_.x_lb[i].template segment<3>(kTau) =
          -params_.tau_max_B_Nm - xs_[i].template segment<3>(kTau);
      qp_.x_ub[i].template segment<3>(kTau) =
          params_.tau_max_B_Nm - xs_[i].template segment<3>(kTau);
    }
    if constexpr (NG > 0) envelope_stage(k);
  }
  // QP warm start (zero deviation from the linearisation point, previous multipliers) and its
  // first factorisation, which do not depend on x0: off the latency path.
  for (auto& v : sol_.x) v.setZero();
  for (auto& v : sol_.u) v.setZero();
  qp_.x0.setZero();
  ipm_.prepare(qp_, sol_);
}

// Envelope rows of stage k (wrench_envelope.hpp), in deviations from the linearisation
// point (x̄_k, ū_k): thrust rows on the wrench state for k ≥ 1 (x_0 is the measured state),
// tilt-rate rows on the input for k < N.
template <int N, int NG>
void NmpcSolver<N, NG>::envelope_stage(int k) noexcept {
  if constexpr (NG > 0) {
    const auto i = idx(k);
    const Vec6 w_bar = xs_[i].template head<6>();
    const Vec6 u_bar = k < N ? Vec6(us_[i]) : Vec6(Vec6::Zero());
    envelope_rows(params_.envelope, w_bar, u_bar, k > 0, k < N, env_dx_, env_du_, qp_.d_lb[i],
                  qp_.d_ub[i]);
    qp_.Dx[i].setZero();
    qp_.Dx[i].template leftCols<6>() = env_dx_;  // x = [f τ ...]: only the wrench enters
    qp_.Du[i] = env_du_;
  } else {
    (void)k;
  }
}

template <int N, int NG>
NmpcInfo NmpcSolver<N, NG>::feedback(const VecX& x0_in) noexcept {
  NmpcInfo info;
  if (!x0_in.allFinite() || ref_ == nullptr) {
    info.status = NmpcStatus::kInvalidInput;
    return info;
  }
  VecX x0 = x0_in;
  // q and −q are the same attitude; take the one next to the linearisation point.
  if (x0.template segment<4>(kQ).dot(xs_[0].template segment<4>(kQ)) < 0.0)
    x0.template segment<4>(kQ) = -x0.template segment<4>(kQ).eval();
  qp_.x0 = x0 - xs_[0];
  // Warm start prepared in linearise(): zero deviation, previous multipliers, first
  // factorisation done.
  info.qp = ipm_.solve(qp_, sol_, qp::WarmStart::kPrepared, deadline_);
  if (info.qp.early_exit) make_wrench_consistent();
  bool finite = info.qp.status != qp::QpStatus::kNumericalFailure;
  for (int k = 0; finite && k <= N; ++k) finite = sol_.x[idx(k)].allFinite();
  for (int k = 0; finite && k < N; ++k) finite = sol_.u[idx(k)].allFinite();
  if (!finite) {
    info.status = NmpcStatus::kQpFailed;
    sol_.valid = false;  // cold start next time
    return info;
  }
  double step = 0.0;
  for (int k = 0; k <= N; ++k) {
    const auto i = idx(k);
    if (k > 0) step = std::fmax(step, sol_.x[i].template lpNorm<Eigen::Infinity>());
    xs_[i] += sol_.x[i];  // |q| is restored in prepare(); here it would reopen the gaps
    if (k < N) {
      step = std::fmax(step, sol_.u[i].template lpNorm<Eigen::Infinity>());
      us_[i] += sol_.u[i];
    }
  }
  xs_[0] = x0;
  info.step_norm = step;
  info.status = info.qp.status == qp::QpStatus::kSolved ? NmpcStatus::kOk
                                                        : NmpcStatus::kQpNotConverged;
  return info;
}

// After an early QP exit the solver has clamped Δu_k and Δx_k onto their boxes separately;
// the wrench states are pure integrators of u (ḟ = u_f, τ̇ = u_τ: rows f, τ of the
// discretised model are f_{k+1} = f_k + Δt·u_k + b_k), so re-integrate them from the clamped
// rates and, where that would leave the wrench box (eq. 15), lower the rate to what reaches
// the bound, still inside its own box (eq. 14). Only if the box pair is infeasible from the
// shifted start (a gap b_k larger than the rate allows) is f_{k+1} clamped alone (a gap the
// next iteration closes). The applied f_0 + u_0 t then stays inside both boxes.
template <int N, int NG>
void NmpcSolver<N, NG>::make_wrench_consistent() noexcept {
  for (int k = 0; k < N; ++k) {
    const auto i = idx(k);
    for (int j = 0; j < 6; ++j) {
      const double bjj = qp_.B[i](j, j);  // Δt (from the integrator rows of the RK4 map)
      const double base = sol_.x[i](j) + qp_.b[i](j);
      double u = std::fmin(std::fmax(sol_.u[i](j), qp_.u_lb[i](j)), qp_.u_ub[i](j));
      double f = base + bjj * u;
      const double lo = qp_.x_lb[i + 1](j), hi = qp_.x_ub[i + 1](j);
      if (bjj > 0.0 && (f < lo || f > hi)) {
        u = ((f < lo ? lo : hi) - base) / bjj;
        u = std::fmin(std::fmax(u, qp_.u_lb[i](j)), qp_.u_ub[i](j));
        f = base + bjj * u;
      }
      sol_.u[i](j) = u;
      sol_.x[i + 1](j) = std::fmin(std::fmax(f, lo), hi);
    }
  }
}

template class NmpcSolver<10>;
template class NmpcSolver<20>;
template class NmpcSolver<10, kEnvelopeRows>;
template class NmpcSolver<20, kEnvelopeRows>;

}  // namespace omav::nmpc
