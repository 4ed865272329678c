#include "core/nmpc/nmpc_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <memory>

#include "core/nmpc/nmpc_controller.hpp"
#include "core/reference/harmonic_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::nmpc {
namespace {

RigidBodyParams body() {
  RigidBodyParams rb;
  rb.mass_kg = 4.5;
  rb.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return rb;
}

// Hover at a fixed pose.
class PoseReference final : public Reference {
 public:
  explicit PoseReference(const Vec3& p, const Quat& q = Quat::Identity()) : p_(p), q_(q) {}
  ReferencePoint evaluate(double) const noexcept override {
    ReferencePoint r;
    r.p_W_m = p_;
    r.q_WB = q_;
    return r;
  }
  const char* name() const noexcept override { return "pose"; }

 private:
  Vec3 p_;
  Quat q_;
};

HarmonicReference figure_eight() {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return HarmonicReference(p, "figure8");
}

NmpcParams params() {
  NmpcParams p;
  p.f_min_B_N = Vec3(-40.0, -40.0, -90.0);
  p.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  p.tau_max_B_Nm = Vec3(6.0, 6.0, 4.0);
  return p;
}

VecX state_at(const ReferencePoint& r, const RigidBodyParams& rb) {
  RigidBodyState s;
  s.p_W_m = r.p_W_m;
  s.q_WB = r.q_WB;
  s.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
  s.w_B_rad_s = r.w_B_rad_s;
  return pack_state(hover_wrench(rb, r.q_WB), s);
}

TEST(NmpcSolver, HoverIsAFixedPoint) {
  const RigidBodyParams rb = body();
  auto s = std::make_unique<NmpcSolver<20>>(params(), rb);
  PoseReference ref(Vec3(0.0, 0.0, 1.0));
  const VecX x0 = state_at(ref.evaluate(0.0), rb);
  s->reset(0.0, x0, ref);
  const NmpcInfo info = s->feedback(x0);
  EXPECT_EQ(info.status, NmpcStatus::kOk);
  for (int k = 0; k < 20; ++k) EXPECT_LE(s->u(k).norm(), 1e-6);
  for (int k = 0; k <= 20; ++k) EXPECT_LE((s->x(k) - x0).norm(), 1e-6);
}

// ---- Independent reference solve: single shooting, Gauss-Newton on U with central finite
// difference Jacobians, the rigid body from core/model (not the NMPC's model code) and the
// residuals built here from eq. (12)-(13) with core/math's quat_error.
struct ShootingProblem {
  RigidBodyParams rb;
  int n_steps;
  double dt;
  int substeps;
  VecX x0;
  std::vector<NodeReference> nodes;
  VecH w_stage;
  VecU w_input;
  Eigen::MatrixXd L_N;  // Q_N = L_N L_Nᵀ

  VecX step(const VecX& x, const VecU& u) const {
    auto f = [&](const VecX& y) {
      VecX yd;
      yd.head<6>() = u;
      yd.tail<13>() = rigid_body_derivative(rb, y.tail<13>(), Wrench::from_stacked(y.head<6>()), {});
      return yd;
    };
    const double h = dt / substeps;
    VecX y = x;
    for (int i = 0; i < substeps; ++i) {
      const VecX k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
      y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return y;
  }
  VecH h(const VecX& x, const NodeReference& r) const {
    VecH e;
    e.head<6>() = x.head<6>() - r.wrench;
    e.segment<3>(6) = x.segment<3>(kP) - r.p_W;
    const Quat q = from_wxyz(x.segment<4>(kQ));
    e.segment<3>(9) = q.normalized() * Vec3(x.segment<3>(kV)) - r.v_W;
    // eq. 13 on the unnormalised q (as the NMPC's residual): vector part of q ⊗ q_r⁻¹.
    const Quat d = q * from_wxyz(r.q).conjugate();
    e.segment<3>(12) = d.w() >= 0.0 ? Vec3(d.vec()) : Vec3(-d.vec());
    e.segment<3>(15) = x.segment<3>(kW) - r.w_B;
    return e;
  }
  Eigen::VectorXd residual(const Eigen::VectorXd& U) const {
    Eigen::VectorXd r(n_steps * kNu + (n_steps - 1) * kNh + kNh);
    VecX x = x0;
    int o = 0;
    for (int k = 0; k < n_steps; ++k) {
      const VecU u = U.segment(k * kNu, kNu);
      const auto& nr = nodes[static_cast<std::size_t>(k)];
      r.segment(o, kNu) = w_input.cwiseSqrt().cwiseProduct(u - nr.wrench_rate);
      o += kNu;
      if (k > 0) {
        r.segment(o, kNh) = w_stage.cwiseSqrt().cwiseProduct(h(x, nr));
        o += kNh;
      }
      x = step(x, u);
    }
    r.segment(o, kNh) = L_N.transpose() * h(x, nodes[static_cast<std::size_t>(n_steps)]);
    return r;
  }
};

Eigen::VectorXd gauss_newton(const ShootingProblem& P, Eigen::VectorXd U, int iters) {
  for (int it = 0; it < iters; ++it) {
    const Eigen::VectorXd r = P.residual(U);
    Eigen::MatrixXd J(r.size(), U.size());
    for (Eigen::Index j = 0; j < U.size(); ++j) {
      Eigen::VectorXd Up = U, Um = U;
      const double h = 1e-5 * std::max(1.0, std::abs(U(j)));
      Up(j) += h;
      Um(j) -= h;
      J.col(j) = (P.residual(Up) - P.residual(Um)) / (2 * h);
    }
    const Eigen::VectorXd dU = -(J.transpose() * J).ldlt().solve(J.transpose() * r);
    U += dU;
    if (dU.lpNorm<Eigen::Infinity>() < 1e-11) break;
  }
  return U;
}

TEST(NmpcSolver, SqpIteratedFromRtiConvergesToIndependentReferenceSolve) {
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.qp_tolerance = 1e-11;
  p.qp_max_iterations = 50;
  auto s = std::make_unique<NmpcSolver<20>>(p, rb);
  const HarmonicReference ref = figure_eight();
  const double t0 = 6.0;
  VecX x0 = state_at(ref.evaluate(t0), rb);
  x0.segment<3>(kP) += Vec3(0.05, -0.03, 0.02);  // off the reference
  x0.segment<3>(kW) += Vec3(0.1, 0.0, -0.1);
  s->reset(t0, x0, ref);
  NmpcInfo info = s->feedback(x0);  // the RTI solution
  ASSERT_EQ(info.status, NmpcStatus::kOk);
  for (int it = 0; it < 30 && info.step_norm > 1e-10; ++it) {
    s->linearise();
    info = s->feedback(x0);
    ASSERT_EQ(info.status, NmpcStatus::kOk);
  }
  EXPECT_LE(info.step_norm, 1e-9);
  // Bounds are inactive here (checked), so the reference solve may ignore them.
  for (int k = 0; k < 20; ++k) EXPECT_LT(s->u(k).head<3>().lpNorm<Eigen::Infinity>(), 0.9 * p.fdot_max_B_N_s.x());

  ShootingProblem P{rb, 20, p.dt_s, p.integrator_substeps, x0, {}, stage_weight_diag(p),
                    input_weight_diag(p), Eigen::MatrixXd()};
  for (int k = 0; k <= 20; ++k) P.nodes.push_back(s->node_reference(k));
  P.L_N = Eigen::MatrixXd(s->terminal().Q_N).llt().matrixL();
  Eigen::VectorXd U0 = Eigen::VectorXd::Zero(20 * kNu);
  const Eigen::VectorXd U = gauss_newton(P, U0, 40);
  double umax = 0.0, du = 0.0;
  for (int k = 0; k < 20; ++k) {
    umax = std::max(umax, s->u(k).lpNorm<Eigen::Infinity>());
    du = std::max(du, (s->u(k) - U.segment(k * kNu, kNu)).lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(umax, 1.0);  // a real manoeuvre
  EXPECT_LE(du, 1e-6 * umax) << "max |u_sqp - u_ref| " << du << " of " << umax;
  // The states are the shooting of those inputs (gaps closed at convergence).
  VecX x = x0;
  for (int k = 0; k < 20; ++k) x = P.step(x, U.segment(k * kNu, kNu));
  EXPECT_LE((s->x(20) - x).segment<3>(kP).norm(), 1e-7);
}

TEST(NmpcSolver, SolutionRespectsWrenchAndRateBoundsWhenTheyAreActive) {
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.fdot_max_B_N_s = Vec3(5.0, 5.0, 5.0);
  p.taudot_max_B_Nm_s = Vec3(1.0, 1.0, 1.0);
  p.f_min_B_N = Vec3(-0.9, -0.9, 0.0);  // laterally bounded: |f_x|, |f_y| ≤ m·0.2 m/s²
  p.f_max_B_N = Vec3(0.9, 0.9, 60.0);
  p.tau_max_B_Nm = Vec3(0.5, 0.5, 0.5);
  auto s = std::make_unique<NmpcSolver<20>>(p, rb);
  PoseReference ref(Vec3(2.0, -1.0, 1.5), quat_from_euler_zyx(0.5, 0.0, 0.0));
  const VecX x0 = state_at(PoseReference(Vec3(0.0, 0.0, 1.0)).evaluate(0.0), rb);
  s->reset(0.0, x0, ref);
  NmpcInfo info = s->feedback(x0);
  for (int it = 0; it < 5; ++it) {
    s->linearise();
    info = s->feedback(x0);
  }
  ASSERT_EQ(info.status, NmpcStatus::kOk);
  int at_bound = 0;
  const double tol = 1e-6;
  for (int k = 0; k < 20; ++k) {
    const VecU u = s->u(k);
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(u(j)), p.fdot_max_B_N_s(j) + tol);
      EXPECT_LE(std::abs(u(3 + j)), p.taudot_max_B_Nm_s(j) + tol);
      at_bound += std::abs(u(j)) > p.fdot_max_B_N_s(j) - 1e-3;
    }
  }
  for (int k = 1; k <= 20; ++k) {
    const VecX x = s->x(k);
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(x(kF + j), p.f_min_B_N(j) - tol);
      EXPECT_LE(x(kF + j), p.f_max_B_N(j) + tol);
      EXPECT_LE(std::abs(x(kTau + j)), p.tau_max_B_Nm(j) + tol);
      at_bound += x(kF + j) > p.f_max_B_N(j) - 1e-3 || x(kF + j) < p.f_min_B_N(j) + 1e-3;
    }
  }
  EXPECT_GT(at_bound, 5);  // the bounds really are active
}

TEST(NmpcSolver, InvalidInputAndInfeasibleQpKeepAFiniteShiftedSolution) {
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.fdot_max_B_N_s = Vec3::Constant(1.0);
  auto s = std::make_unique<NmpcSolver<20>>(p, rb);
  PoseReference ref(Vec3(0.0, 0.0, 1.0));
  VecX x0 = state_at(ref.evaluate(0.0), rb);
  s->reset(0.0, x0, ref);
  ASSERT_EQ(s->feedback(x0).status, NmpcStatus::kOk);
  s->prepare(0.01, ref);
  const VecX before = s->x(3);
  VecX bad = x0;
  bad(kP) = std::nan("");
  EXPECT_EQ(s->feedback(bad).status, NmpcStatus::kInvalidInput);
  EXPECT_EQ(s->x(3), before);
  // Measured force 20 N above its bound with a 1 N/s rate bound: no feasible x_1.
  x0(kF + 2) = p.f_max_B_N.z() + 20.0;
  const NmpcInfo info = s->feedback(x0);
  EXPECT_NE(info.status, NmpcStatus::kOk);
  for (int k = 0; k <= 20; ++k) EXPECT_TRUE(s->x(k).allFinite());
  for (int k = 0; k < 20; ++k) EXPECT_TRUE(s->u(k).allFinite());
}

TEST(NmpcSolver, PrepareAndFeedbackDoNotTouchTheHeap) {
  const RigidBodyParams rb = body();
  auto s = std::make_unique<NmpcSolver<20>>(params(), rb);
  const HarmonicReference ref = figure_eight();
  VecX x0 = state_at(ref.evaluate(5.0), rb);
  s->reset(5.0, x0, ref);
  s->feedback(x0);
  omav::test::HeapGuard g;
  for (int i = 1; i <= 10; ++i) {
    s->prepare(5.0 + 0.01 * i, ref);
    x0 = s->x(0);
    s->feedback(x0);
  }
  EXPECT_EQ(g.count(), 0u);
}

TEST(NmpcSolver, QpsHaveTheStructureTheirSolverIsHintedWith) {
  // The QP solver skips what its structure hints declare zero (integrator rows of A and B,
  // S = 0, diagonal R, envelope rows on the wrench only): every QP the NMPC builds must have
  // that structure exactly, with the bounds active and inactive, with and without envelope.
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.fdot_max_B_N_s = Vec3::Constant(8.0);  // active on the figure eight
  const HarmonicReference ref = figure_eight();
  auto s = std::make_unique<NmpcSolver<20>>(p, rb);
  auto e = std::make_unique<NmpcSolver<20, kEnvelopeRows>>(p, rb);
  VecX x0 = state_at(ref.evaluate(3.0), rb);
  s->reset(3.0, x0, ref);
  e->reset(3.0, x0, ref);
  int not_ok = 0;
  for (int i = 0; i < 40; ++i) {
    const double t = 3.0 + 0.05 * i;
    EXPECT_TRUE(NmpcSolver<20>::QpSolver::satisfies_structure(s->qp())) << "tick " << i;
    EXPECT_TRUE((NmpcSolver<20, kEnvelopeRows>::QpSolver::satisfies_structure(e->qp()))) << i;
    not_ok += s->feedback(x0).status != NmpcStatus::kOk;
    e->feedback(x0);
    EXPECT_TRUE(NmpcSolver<20>::QpSolver::satisfies_structure(s->qp())) << "tick " << i;
    s->prepare(t + 0.05, ref);
    e->prepare(t + 0.05, ref);
    x0 = s->x(0);
  }
  EXPECT_EQ(not_ok, 0);
}

// Closed loop on the rigid-body plant (no actuator dynamics): the applied wrench is the
// controller's trajectory evaluated at the plant's 1 kHz steps.
struct LoopResult {
  Vec3 rmse_p_m, rmse_euler_rad;
  double max_qnorm_err;
  double max_fdot, max_taudot;
  Vec3 max_f_N, max_tau_Nm;
  unsigned failures;
  unsigned early_exits;     // ticks whose QP ended early (cap or budget)
  unsigned deadline_exits;  // of which by the time budget (the controller's counter)
  unsigned deadline_status; // ticks compute() returned kDeadline
};

struct NoTick {
  void operator()(const NmpcController&) const {}
};

// `on_tick(controller)` runs after every compute(); `setup` may set the deadline clock.
template <class OnTick = NoTick>
LoopResult closed_loop_with(const NmpcParams& p, double duration_s, OnTick&& on_tick = {},
                            void (*setup)(NmpcController&) = nullptr) {
  const RigidBodyParams rb = body();
  auto c = NmpcController::create(p, rb);
  EXPECT_TRUE(c);
  if (setup != nullptr) setup(*c);
  const HarmonicReference ref = figure_eight();
  RigidBodyState s;
  s.p_W_m = Vec3(0.0, 0.0, 1.0);
  WrenchTrajectory traj;
  Wrench w_applied = hover_wrench(rb, s.q_WB);
  Vec3 se_p = Vec3::Zero(), se_e = Vec3::Zero();
  LoopResult res{};
  res.max_f_N.setZero();
  res.max_tau_Nm.setZero();
  int n = 0;
  const int steps = static_cast<int>(duration_s / 0.01);
  Wrench w_prev = w_applied;
  std::size_t heap = 0;
  for (int i = 0; i < steps; ++i) {
    omav::test::HeapGuard g;
    const double t = 0.01 * i;
    ControllerInput in;
    in.t_s = t;
    in.x = s;
    in.w_applied = w_applied;
    in.ref = &ref;
    const ControllerStatus st = c->compute(in, traj);
    if (st == ControllerStatus::kDeadline) ++res.deadline_status;
    if (st == ControllerStatus::kNotConverged || st == ControllerStatus::kDeadline) ++res.early_exits;
    else if (st != ControllerStatus::kOk) ++res.failures;
    on_tick(*c);  // must not allocate either (it is inside the guard)
    c->prepare(t + 0.01);
    for (int j = 0; j < 10; ++j) {
      const double tj = t + 0.001 * j;
      const Wrench w = traj.at(tj + 0.0005);
      s = rigid_body_rk4(rb, s, w, {}, 0.001);
      w_applied = traj.at(tj + 0.001);
      res.max_f_N = res.max_f_N.cwiseMax(w_applied.f_B_N.cwiseAbs());
      res.max_tau_Nm = res.max_tau_Nm.cwiseMax(w_applied.tau_B_Nm.cwiseAbs());
      const Vec6 rate = (w_applied.stacked() - w_prev.stacked()) / 0.001;
      w_prev = w_applied;
      res.max_fdot = std::max(res.max_fdot, rate.head<3>().lpNorm<Eigen::Infinity>());
      res.max_taudot = std::max(res.max_taudot, rate.tail<3>().lpNorm<Eigen::Infinity>());
    }
    heap += g.count();
    for (int k = 0; k <= c->solver().horizon(); ++k)
      res.max_qnorm_err = std::max(res.max_qnorm_err,
                                   std::abs(c->solver().x(k).segment<4>(kQ).norm() - 1.0));
    if (t >= 5.0) {
      const ReferencePoint r = ref.evaluate(t + 0.01);
      se_p += (s.p_W_m - r.p_W_m).cwiseAbs2();
      const Vec3 de = euler_zyx(s.q_WB) - euler_zyx(r.q_WB);
      se_e += Vec3(wrap_pi(de(0)), wrap_pi(de(1)), wrap_pi(de(2))).cwiseAbs2();
      ++n;
    }
  }
  EXPECT_EQ(heap, 0u);  // compute() and prepare() of every tick, the first (reset) included
  res.rmse_p_m = (se_p / n).cwiseSqrt();
  res.rmse_euler_rad = (se_e / n).cwiseSqrt();
  res.deadline_exits = c->deadline_count();
  EXPECT_EQ(res.deadline_status, res.deadline_exits);  // the status says what ended the solve
  return res;
}

LoopResult closed_loop(ApplyMode mode, double duration_s, double lead_s = 0.0,
                       const Vec3& f_max = Vec3(40.0, 40.0, 90.0)) {
  NmpcParams p = params();
  p.apply = mode;
  p.actuator_lead_s = lead_s;
  p.f_max_B_N = f_max;
  p.f_min_B_N = -f_max;
  LoopResult r = closed_loop_with(p, duration_s);
  r.failures += r.early_exits;  // these tests ask for a converged QP on every tick
  return r;
}

TEST(NmpcController, ClosedLoopFigureEightOnTheRigidBodyTracksToMillimetres) {
  const LoopResult r = closed_loop(ApplyMode::kInterpolate, 20.0);
  std::printf("rigid-body closed loop (interpolate): RMSE p [%.2e %.2e %.2e] m, "
              "euler zyx [%.3f %.3f %.3f] deg, max |fdot| %.1f N/s, |taudot| %.2f Nm/s\n",
              r.rmse_p_m.x(), r.rmse_p_m.y(), r.rmse_p_m.z(), r.rmse_euler_rad.x() * 57.2958,
              r.rmse_euler_rad.y() * 57.2958, r.rmse_euler_rad.z() * 57.2958, r.max_fdot,
              r.max_taudot);
  EXPECT_EQ(r.failures, 0u);
  EXPECT_LE(r.rmse_p_m.maxCoeff(), 0.005);
  EXPECT_LE(r.rmse_euler_rad.maxCoeff(), 0.25 / 57.2958);
  // 2000 steps: |q| − 1 at the nodes stays at one prepare-to-feedback step's drift.
  EXPECT_LE(r.max_qnorm_err, 1e-6);
  const NmpcParams p = params();
  EXPECT_LE(r.max_fdot, p.fdot_max_B_N_s.maxCoeff() * (1 + 1e-6));
  EXPECT_LE(r.max_taudot, p.taudot_max_B_Nm_s.maxCoeff() * (1 + 1e-6));
}

TEST(NmpcController, LeadAndLateralForceBoundKeepEveryAppliedWrenchInsideItsBounds) {
  // Paper Fig. 10: |f_x|, |f_y| ≤ m·0.2 m/s² = 0.9 N, with the actuator lead on: every
  // wrench applied at 1 kHz over the whole run is inside the bounds, rates inside eq. (14).
  const Vec3 f_max(0.9, 0.9, 90.0);
  const LoopResult r = closed_loop(ApplyMode::kInterpolate, 20.0, 0.025, f_max);
  const NmpcParams p = params();
  EXPECT_EQ(r.failures, 0u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_LE(r.max_f_N(j), f_max(j) * (1 + 1e-6)) << j;
    EXPECT_LE(r.max_tau_Nm(j), p.tau_max_B_Nm(j) * (1 + 1e-6)) << j;
  }
  EXPECT_LE(r.max_fdot, p.fdot_max_B_N_s.maxCoeff() * (1 + 1e-6));
  EXPECT_LE(r.max_taudot, p.taudot_max_B_Nm_s.maxCoeff() * (1 + 1e-6));
  EXPECT_GT(r.max_f_N.head<2>().maxCoeff(), 0.85);  // the bound is reached
  EXPECT_LE(r.rmse_p_m.maxCoeff(), 0.05);            // and it still tracks (tilting)
  std::printf("lateral bound 0.9 N: RMSE p [%.2e %.2e %.2e] m, max |f| [%.3f %.3f %.2f] N\n",
              r.rmse_p_m.x(), r.rmse_p_m.y(), r.rmse_p_m.z(), r.max_f_N.x(), r.max_f_N.y(),
              r.max_f_N.z());
}

TEST(NmpcController, InterpolateAppliesThePredictionFromTheAppliedWrenchAndZohAppliesF1) {
  const RigidBodyParams rb = body();
  const HarmonicReference ref = figure_eight();
  for (const ApplyMode mode : {ApplyMode::kInterpolate, ApplyMode::kZeroOrderHold}) {
    NmpcParams p = params();
    p.apply = mode;
    auto c = NmpcController::create(p, rb);
    ASSERT_TRUE(c);
    ControllerInput in;
    in.t_s = 6.0;
    in.ref = &ref;
    const ReferencePoint r = ref.evaluate(6.0);
    in.x.p_W_m = r.p_W_m + Vec3(0.02, 0.0, 0.0);
    in.x.q_WB = r.q_WB;
    in.x.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
    in.w_applied = Wrench{Vec3(0.5, -0.3, 44.0), Vec3(0.01, 0.02, -0.01)};
    WrenchTrajectory out;
    ASSERT_EQ(c->compute(in, out), ControllerStatus::kOk);
    ASSERT_TRUE(out.valid);
    EXPECT_DOUBLE_EQ(out.t0_s, 6.0);
    EXPECT_DOUBLE_EQ(out.segment_s, p.dt_s);
    // The wrench states of x0 are the applied wrench (x_0 of the solution).
    EXPECT_LE((c->solver().x(0).head<6>() - in.w_applied.stacked()).norm(), 1e-12);
    if (mode == ApplyMode::kInterpolate) {
      EXPECT_LE((out.w0.stacked() - in.w_applied.stacked()).norm(), 1e-12);  // continuous
      EXPECT_LE((out.wdot - c->solver().u(0)).norm(), 1e-12);
      // f(t0 + Δt) = f_1 of the prediction.
      EXPECT_LE((out.at(6.0 + p.dt_s).stacked() - c->solver().x(1).head<6>()).norm(), 1e-9);
    } else {
      EXPECT_LE((out.w0.stacked() - c->solver().x(1).head<6>()).norm(), 1e-12);
      EXPECT_EQ(out.wdot, Vec6::Zero());
    }
  }
}

TEST(NmpcController, ActuatorLeadKeepsTheCommandContinuousAndLeadsTheRamp) {
  // With a lead T each new segment starts at the wrench being applied (no jump, so no
  // unbounded tilt rate) and steers towards f + T·ḟ of the prediction.
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.actuator_lead_s = 0.025;
  auto c = NmpcController::create(p, rb);
  ASSERT_TRUE(c);
  const HarmonicReference ref = figure_eight();
  RigidBodyState s;
  s.p_W_m = Vec3(0.0, 0.0, 1.0);
  WrenchTrajectory traj;
  Wrench w_applied = hover_wrench(rb, s.q_WB);
  double max_jump = 0.0, lead_err = 0.0;
  for (int i = 0; i < 800; ++i) {
    const double t = 0.01 * i;
    ControllerInput in;
    in.t_s = t;
    in.x = s;
    in.w_applied = w_applied;
    in.ref = &ref;
    const WrenchTrajectory prev = traj;
    ASSERT_EQ(c->compute(in, traj), ControllerStatus::kOk);
    if (prev.valid) max_jump = std::max(max_jump, (traj.at(t).stacked() - prev.at(t).stacked()).norm());
    if (t > 5.0) {
      // After the transient the command runs ≈ T ahead of the prediction's wrench.
      const Vec6 pred_ahead = c->solver().x(0).head<6>() + p.actuator_lead_s * c->solver().u(0);
      lead_err = std::max(lead_err, (traj.at(t + 0.01).stacked() -
                                     (pred_ahead + 0.01 * c->solver().u(0))).norm());
    }
    c->prepare(t + 0.01);
    for (int j = 0; j < 10; ++j) s = rigid_body_rk4(rb, s, traj.at(t + 0.001 * j + 0.0005), {}, 0.001);
    w_applied = traj.at(t + 0.01);
  }
  EXPECT_LE(max_jump, 1e-12);
  EXPECT_LE(lead_err, 0.05);  // N, against a wrench of ~44 N changing at up to ~15 N/s
}


TEST(NmpcController, AfterAResetTheFirstWrenchStateIsTheAppliedWrenchNotTheOldOutputExtrapolated) {
  // omav_fc's second take-off (issue 12): the controller is reset with a new reference whose
  // flight time starts again at 0. With an actuator lead the wrench state of x0 is w_applied
  // minus the offset of the last command from the last prediction, evaluated now; the last
  // command of the previous flight (t0 ≈ 3 s) extrapolated to t = 0 is no offset at all but
  // 3 s × its wrench rate. After a reset x0's wrench must be the applied wrench.
  const RigidBodyParams rb = body();
  NmpcParams p = params();
  p.actuator_lead_s = 0.025;
  auto c = NmpcController::create(p, rb);
  ASSERT_TRUE(c);
  const HarmonicReference fig8 = figure_eight();
  RigidBodyState s;
  s.p_W_m = Vec3(0.0, 0.0, 1.0);
  WrenchTrajectory traj;
  Wrench w_applied = hover_wrench(rb, s.q_WB);
  for (int i = 0; i < 300; ++i) {  // first flight: 3 s of the figure eight (ramping up)
    const double t = 0.01 * i;
    ControllerInput in;
    in.t_s = t;
    in.x = s;
    in.w_applied = w_applied;
    in.ref = &fig8;
    ASSERT_EQ(c->compute(in, traj), ControllerStatus::kOk);
    c->prepare(t + 0.01);
    for (int j = 0; j < 10; ++j) s = rigid_body_rk4(rb, s, traj.at(t + 0.001 * j + 0.0005), {}, 0.001);
    w_applied = traj.at(t + 0.01);
  }
  ASSERT_GT(c->solver().u(0).norm(), 0.1) << "the last command must have a wrench rate for the test to bite";
  // Second flight: landed elsewhere, at rest, hover wrench applied, a new reference from t = 0.
  RigidBodyState s2;
  s2.p_W_m = Vec3(0.5, 0.2, 1.0);
  const PoseReference hold(s2.p_W_m);
  ControllerInput in;
  in.t_s = 0.0;
  in.x = s2;
  in.w_applied = hover_wrench(rb, s2.q_WB);
  in.ref = &hold;
  ASSERT_EQ(c->compute(in, traj), ControllerStatus::kOk);
  EXPECT_LE((c->solver().x(0).head<6>() - in.w_applied.stacked()).norm(), 1e-9);
  EXPECT_LE((traj.w0.stacked() - in.w_applied.stacked()).norm(), 1e-9) << "no jump from the applied wrench";
}

// ---- Issue 14: the rate-bound figure eight (ḟ ≤ 8 N/s is active on most ticks).
NmpcParams rate_bound_params() {
  NmpcParams p = params();
  p.fdot_max_B_N_s = Vec3::Constant(8.0);
  return p;
}

// Re-solves every tick's QP (exactly the one feedback() solved, x0 included) from a cold
// start with a second solver of the same options, and compares iteration counts.
struct ColdStartComparison {
  using Solver = NmpcSolver<20>;
  explicit ColdStartComparison(const NmpcParams& p) {
    qp::QpOptions o;
    o.max_iterations = p.qp_max_iterations;
    o.tol_stationarity = o.tol_equality = o.tol_complementarity = p.qp_tolerance;
    ipm = std::make_unique<Solver::QpSolver>(o);
  }
  void operator()(const NmpcController& c) {
    const auto& s = dynamic_cast<const Solver&>(c.solver());
    *qp = s.qp();
    const qp::QpInfo cold = ipm->solve(*qp, *sol, qp::WarmStart::kCold);
    const qp::QpInfo& warm = c.last_info().qp;
    ++ticks;
    cold_solved += cold.status == qp::QpStatus::kSolved;
    warm_solved += warm.status == qp::QpStatus::kSolved;
    if (warm.iterations > cold.iterations) ++warm_worse;
    warm_total += warm.iterations;
    cold_total += cold.iterations;
    warm_max = std::max(warm_max, warm.iterations);
    cold_max = std::max(cold_max, cold.iterations);
    bound_active_ticks += warm.iterations > 1;
  }
  std::unique_ptr<Solver::Qp> qp = std::make_unique<Solver::Qp>();
  std::unique_ptr<Solver::QpSolution> sol = std::make_unique<Solver::QpSolution>();
  std::unique_ptr<Solver::QpSolver> ipm;
  int ticks{0}, cold_solved{0}, warm_solved{0}, warm_worse{0}, warm_total{0}, cold_total{0};
  int warm_max{0}, cold_max{0}, bound_active_ticks{0};
};

TEST(NmpcController, WarmStartNeverNeedsMoreQpIterationsThanAColdStartOnTheRateBoundFigureEight) {
  const NmpcParams p = rate_bound_params();
  ColdStartComparison cmp(p);
  const LoopResult r = closed_loop_with(p, 20.0, cmp);
  std::printf("8 N/s figure eight, %d ticks: QP iterations warm total %d max %d, cold total %d "
              "max %d; warm > cold on %d ticks; %d ticks with > 1 iteration\n",
              cmp.ticks, cmp.warm_total, cmp.warm_max, cmp.cold_total, cmp.cold_max,
              cmp.warm_worse, cmp.bound_active_ticks);
  EXPECT_EQ(r.failures, 0u);
  EXPECT_EQ(r.early_exits, 0u);
  EXPECT_EQ(cmp.ticks, 2000);
  EXPECT_EQ(cmp.warm_solved, cmp.ticks);
  EXPECT_EQ(cmp.cold_solved, cmp.ticks);  // the comparison is against converged cold solves
  EXPECT_GT(cmp.bound_active_ticks, 100);  // the bound really moves the active set
  EXPECT_GE(r.max_fdot, 8.0 * (1 - 1e-3));  // and it is reached
  EXPECT_EQ(cmp.warm_worse, 0);
  EXPECT_LT(cmp.warm_total, cmp.cold_total);
}

// Deterministic clock for the deadline: every reading advances by *ctx µs, i.e. the solver
// sees every interior-point iteration take exactly that long.
double g_fake_now_us = 0.0;
double fake_clock(void* ctx) noexcept {
  g_fake_now_us += *static_cast<double*>(ctx);
  return g_fake_now_us;
}
double g_iteration_us = 100.0;
void use_fake_clock(NmpcController& c) { c.set_clock(&fake_clock, &g_iteration_us); }

void expect_every_bound_held(const LoopResult& r, const NmpcParams& p) {
  for (int j = 0; j < 3; ++j) {
    EXPECT_LE(r.max_f_N(j), p.f_max_B_N(j) * (1 + 1e-9)) << j;
    EXPECT_LE(r.max_tau_Nm(j), p.tau_max_B_Nm(j) * (1 + 1e-9)) << j;
  }
  EXPECT_LE(r.max_fdot, p.fdot_max_B_N_s.maxCoeff() * (1 + 1e-9));
  EXPECT_LE(r.max_taudot, p.taudot_max_B_Nm_s.maxCoeff() * (1 + 1e-9));
}

TEST(NmpcController, ForcedEarlyTerminationHoldsEveryBoundOverTheWholeRunAndDegradesGracefully) {
  const NmpcParams p = rate_bound_params();
  const LoopResult full = closed_loop_with(p, 20.0);
  ASSERT_EQ(full.early_exits, 0u);
  // Time budget 250 µs at 100 µs per iteration: at most 2 iterations per feedback.
  NmpcParams pb = p;
  pb.qp_feedback_budget_us = 250.0;
  const LoopResult budget = closed_loop_with(pb, 20.0, NoTick{}, &use_fake_clock);
  // Iteration cap 1: the harshest early exit, one interior-point iteration per tick.
  NmpcParams pc = p;
  pc.qp_max_iterations = 1;
  const LoopResult cap = closed_loop_with(pc, 20.0);
  for (const LoopResult* r : {&full, &budget, &cap}) {
    std::printf("8 N/s: early exits %u (deadline %u), RMSE p [%.2f %.2f %.2f] mm, euler "
                "[%.3f %.3f %.3f] deg, max |fdot| %.4f N/s, max |f| [%.2f %.2f %.2f] N\n",
                r->early_exits, r->deadline_exits, 1e3 * r->rmse_p_m.x(), 1e3 * r->rmse_p_m.y(),
                1e3 * r->rmse_p_m.z(), r->rmse_euler_rad.x() * 57.2958,
                r->rmse_euler_rad.y() * 57.2958, r->rmse_euler_rad.z() * 57.2958, r->max_fdot,
                r->max_f_N.x(), r->max_f_N.y(), r->max_f_N.z());
  }
  // Early termination really happened, and was counted as what ended it.
  EXPECT_GT(budget.early_exits, 100u);
  EXPECT_EQ(budget.deadline_exits, budget.early_exits);
  EXPECT_GT(cap.early_exits, 100u);
  EXPECT_EQ(cap.deadline_exits, 0u);
  for (const LoopResult* r : {&budget, &cap}) {
    EXPECT_EQ(r->failures, 0u);
    expect_every_bound_held(*r, p);
    // Stable and graceful: tracking within 2× the converged run's (+0.5 mm, +0.02°).
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(r->rmse_p_m(j), 2.0 * full.rmse_p_m(j) + 5e-4) << j;
      EXPECT_LE(r->rmse_euler_rad(j), 2.0 * full.rmse_euler_rad(j) + 0.02 / 57.2958) << j;
    }
    // |q| − 1 at the nodes: one unconverged step's drift more than the converged run's 1e-6.
    EXPECT_LE(r->max_qnorm_err, 1e-5);
  }
}

}  // namespace
}  // namespace omav::nmpc
