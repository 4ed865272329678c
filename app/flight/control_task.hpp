#pragma once
// The 100 Hz control step, the same code in omav_sim (lock-step) and omav_fc (its own
// thread): read the newest state sample, reject it if invalid, non-finite or stale, run the
// wrench controller (feedback), publish the wrench trajectory, then prepare the next step.
// step() is noexcept, never blocks and never allocates.
#include <cstdint>

#include "core/control/wrench_controller.hpp"
#include "hal/state_input.hpp"

namespace omav::flight {

struct ControlTaskParams {
  double period_s{0.01};
  double max_state_age_s{0.03};   // older samples are stale (3 NMPC periods)
  RigidBodyParams model;          // for the hover wrench before the first trajectory
};

struct ControlTickResult {
  ControllerStatus status{ControllerStatus::kOk};
  bool state_ok{false};           // a fresh, valid, finite sample was used
  double compute_s{0.0};          // feedback (compute) wall time
  double prepare_s{0.0};          // prepare wall time
};

struct ControlTaskCounters {
  std::uint64_t ticks{0};
  std::uint64_t no_state{0};
  std::uint64_t stale_state{0};
  std::uint64_t invalid_state{0};
  std::uint64_t controller_errors{0};   // status other than ok
  std::uint64_t unusable_outputs{0};    // output rejected (invalid or non-finite): trajectory held
};

class ControlTask {
 public:
  ControlTask(WrenchController& controller, const Reference& reference, hal::StateInput& state,
              const ControlTaskParams& params) noexcept
      : ctrl_(&controller), ref_(reference), state_(state), p_(params) {}

  /// One control tick at time now. `traj` is the trajectory being applied (in: for the
  /// wrench being applied now; out: the new one when the controller succeeded). The new
  /// trajectory starts at the stamp of the state sample it was computed from.
  ControlTickResult step(std::int64_t now_ns, const Disturbance& d_hat, WrenchTrajectory& traj) noexcept;

  /// Swap the controller (failsafe to PD). The new controller is reset on the next step.
  void set_controller(WrenchController& c) noexcept {
    ctrl_ = &c;
    needs_reset_ = true;
  }
  WrenchController& controller() noexcept { return *ctrl_; }
  const ControlTaskCounters& counters() const noexcept { return n_; }
  const hal::StateMeasurement& last_state() const noexcept { return last_; }

 private:
  WrenchController* ctrl_;
  const Reference& ref_;
  hal::StateInput& state_;
  ControlTaskParams p_;
  ControlTaskCounters n_;
  hal::StateMeasurement last_;
  bool needs_reset_{true};
};

/// True if every number in the sample is finite and the quaternion is (close to) unit.
bool state_is_finite(const RigidBodyState& x) noexcept;

}  // namespace omav::flight
