#pragma once
// Tunable numbers of the NMPC (parsed from the `nmpc:` section of config/omav.yaml by
// app/config/nmpc_config). Weights are the diagonals of Q and R of eq. (11)-(12); bounds are
// eq. (14) (wrench rates, the inputs) and eq. (15) (body force, per axis, and torque).
#include <cstdint>

#include "core/math/quaternion.hpp"
#include "core/model/rigid_body.hpp"
#include "core/nmpc/wrench_envelope.hpp"

namespace omav::nmpc {

/// How the wrench of a solution is applied between NMPC updates.
enum class ApplyMode : std::uint8_t {
  kInterpolate,  // f(t) = f_0 + u_0 (t − t_0): the prediction's wrench when it is due
  kZeroOrderHold,  // the paper: hold f_1, τ_1 (the wrench predicted 1 Δt ahead)
};

/// Horizon lengths compiled into the solver (fixed memory). N must be one of these.
inline constexpr int kCompiledHorizons[] = {10, 20};

struct NmpcParams {
  int horizon_steps{20};        // N
  double dt_s{0.05};            // Δt, shooting interval
  int integrator_substeps{2};   // RK4 steps per interval
  // Q diagonal on h of eq. (12), per block of 3: f_B, τ_B, p_W, v_W, q_err, ω_B.
  Vec3 q_force{Vec3::Constant(0.0)};
  Vec3 q_torque{Vec3::Constant(0.0)};
  Vec3 q_position{Vec3::Constant(200.0)};
  Vec3 q_velocity{Vec3::Constant(20.0)};
  Vec3 q_attitude{Vec3::Constant(200.0)};
  Vec3 q_rate{Vec3::Constant(5.0)};
  // R diagonal on u = [ḟ, τ̇].
  Vec3 r_force_rate{Vec3::Constant(1e-3)};
  Vec3 r_torque_rate{Vec3::Constant(1e-2)};
  // Bounds: body force per axis (eq. 15; lower and upper), torque, and rates (eq. 14).
  Vec3 f_min_B_N{Vec3::Constant(-60.0)};
  Vec3 f_max_B_N{Vec3::Constant(60.0)};
  Vec3 tau_max_B_Nm{Vec3::Constant(5.0)};
  Vec3 fdot_max_B_N_s{Vec3::Constant(200.0)};
  Vec3 taudot_max_B_Nm_s{Vec3::Constant(40.0)};
  // Actuator envelope (issue 16, docs/envelope.md): with kEnvelope the per-unit thrust and
  // tilt-rate rows of wrench_envelope.hpp are added to the boxes above; `envelope` holds the
  // platform's data (make_wrench_envelope, filled where the geometry is known).
  WrenchConstraints wrench_constraints{WrenchConstraints::kBox};
  WrenchEnvelope envelope;
  // Terminal weight Q_N from the CARE at hover (true) or Q_N = Q (false).
  bool terminal_care{true};
  // Solver.
  int sqp_iterations{1};        // SQP iterations per control step (1 = real-time iteration)
  ApplyMode apply{ApplyMode::kInterpolate};
  // interpolate only: lead T for a first-order actuator lag of time constant T (rotor and
  // servo dynamics the model of eq. 4-5 does not have): the command steers continuously,
  // within the rate bounds, towards f + T·ḟ of the prediction. 0: the wrench exactly when due.
  double actuator_lead_s{0.0};
  int qp_max_iterations{25};
  double qp_tolerance{1e-6};    // KKT tolerance of the QP (stationarity, equality, s·λ)
  double qp_warm_start_min{1e-8};  // warm start: multipliers raised to ≥ this
  // Warm start: bounds with a slack below this (N, N·m, N/s, N·m/s: the bounds' units) are
  // re-opened to it. Chosen by measurement (docs/nmpc-measurements.md): the old single floor
  // 1e-8 needed more interior-point iterations than a cold start when the active set moved.
  double qp_warm_start_slack_min{1.0};
  double qp_warm_start_near_min{1e-3};  // multiplier floor of the bounds re-opened so
  // Deadline of feedback(): time budget of the QP solve [µs] (0: none; needs a clock, see
  // NmpcSolverBase::set_clock). Together with qp_max_iterations it bounds the latency; an
  // early exit applies the best iterate made feasible for the boxes and is counted.
  // Without a clock it is inert (core tests and benches that set none).
  double qp_feedback_budget_us{200.0};
};

}  // namespace omav::nmpc
