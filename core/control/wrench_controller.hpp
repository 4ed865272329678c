#pragma once
// The interface every wrench controller (PD baseline, NMPC, NMPC+EKF) implements.
// The flight stack calls compute() at the controller rate (100 Hz) and prepare() right after,
// off the latency path. Both are noexcept, never allocate and never block.
#include <cstdint>

#include "core/model/rigid_body.hpp"
#include "core/reference/reference.hpp"

namespace omav {

/// What a controller sees at one control tick.
struct ControllerInput {
  double t_s{0.0};                  // time of the state sample
  RigidBodyState x;                 // current state estimate
  Wrench w_applied;                 // wrench the allocation is applying at t_s
  Disturbance d_hat;                // disturbance estimate (zero without an observer)
  const Reference* ref{nullptr};    // reference, evaluated by the controller as it needs
};

/// The wrench to apply from t0 on: w(t) = w0 + wdot·(t − t0) for t − t0 ≤ segment_s, held
/// at w0 + wdot·segment_s afterwards. A PD controller gives wdot = 0 (zero-order hold).
struct WrenchTrajectory {
  double t0_s{0.0};
  Wrench w0;
  Vec6 wdot{Vec6::Zero()};
  double segment_s{0.0};
  bool valid{false};

  Wrench at(double t_s) const noexcept {
    double tau = t_s - t0_s;
    tau = tau < 0.0 ? 0.0 : (tau > segment_s ? segment_s : tau);
    return Wrench::from_stacked(w0.stacked() + wdot * tau);
  }
  /// dw/dt at t_s: wdot inside the segment [t0, t0 + segment_s], zero outside (the wrench
  /// is held there). The one place this "ẇ only inside the segment" rule is written.
  Vec6 rate_at(double t_s) const noexcept {
    const double tau = t_s - t0_s;
    return (valid && tau >= 0.0 && tau <= segment_s) ? wdot : Vec6::Zero();
  }
};

enum class ControllerStatus : std::uint8_t {
  kOk = 0,
  kNotConverged,   // solver stopped early; output is still usable
  kFailed,         // solver failed; output is the shifted previous solution
  kInvalidInput,   // NaN or otherwise unusable input; output held
  kDeadline,       // solver stopped at its time budget (a kind of kNotConverged); output usable
};

inline const char* to_string(ControllerStatus s) noexcept {
  switch (s) {
    case ControllerStatus::kOk: return "ok";
    case ControllerStatus::kNotConverged: return "not_converged";
    case ControllerStatus::kFailed: return "failed";
    case ControllerStatus::kInvalidInput: return "invalid_input";
    case ControllerStatus::kDeadline: return "deadline";
  }
  return "unknown";
}

class WrenchController {
 public:
  virtual ~WrenchController() = default;
  /// Latency path: compute the wrench trajectory for the state in `in`.
  virtual ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept = 0;
  /// Off the latency path, after compute(): prepare the next step (NMPC linearisation).
  virtual void prepare(double /*t_next_s*/) noexcept {}
  /// Forget the warm start (after a failsafe or a reference switch).
  virtual void reset(const ControllerInput& /*in*/) noexcept {}
  virtual const char* name() const noexcept = 0;
};

}  // namespace omav
