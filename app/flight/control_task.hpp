#pragma once
// The 100 Hz control step inside FlightStep::control(): read the newest accepted state
// sample, refuse it if invalid, non-finite, stale or future-stamped (app/flight/state_age.hpp),
// run the wrench controller (feedback) and hand out the wrench trajectory (step()); then,
// off the latency path, prepare the next step (prepare(): RTI preparation phase). Controllers see flight time: (stamp − time origin). No clock of its own: the
// compute time is measured with an injected stopwatch. noexcept, never blocks or allocates.
#include <cstdint>

#include "app/flight/state_age.hpp"
#include "core/control/wrench_controller.hpp"
#include "hal/clock.hpp"
#include "hal/state_input.hpp"

namespace omav::flight {

struct ControlTaskParams {
  double period_s{0.01};
  StateAgeRule age;               // stale after 3 NMPC periods, future beyond 5 ms
  RigidBodyParams model;          // for the hover wrench before the first trajectory
};

struct ControlTickResult {
  ControllerStatus status{ControllerStatus::kOk};
  bool state_ok{false};           // a fresh, valid, finite sample was used
  double compute_s{0.0};          // feedback (compute) time by the stopwatch (0 without)
  bool planned{false};            // a new trajectory was handed out (from last_state())
};

struct ControlTaskCounters {
  std::uint64_t ticks{0};
  std::uint64_t no_state{0};
  std::uint64_t stale_state{0};         // stale or stamped in the future
  std::uint64_t invalid_state{0};
  std::uint64_t controller_errors{0};   // status other than ok
  std::uint64_t not_converged{0};       // ... of which not converged: the NMPC's QP ended early
                                        // (iteration cap or feedback deadline), plan still used
  std::uint64_t deadline_exits{0};      // ... of which the feedback time budget ended the QP
  std::uint64_t unusable_outputs{0};    // output rejected (invalid or non-finite): trajectory held
};

class ControlTask {
 public:
  ControlTask(WrenchController& controller, const Reference& reference, hal::StateInput& state,
              const ControlTaskParams& params, const hal::Clock* stopwatch = nullptr) noexcept
      : ctrl_(&controller), ref_(reference), state_(state), p_(params), stopwatch_(stopwatch) {}

  /// One control tick at time now. `traj` is the trajectory being applied (in: for the
  /// wrench being applied now; out: the new one when the controller succeeded). The new
  /// trajectory starts at the stamp of the state sample it was computed from (flight time:
  /// stamp − time origin).
  ControlTickResult step(std::int64_t now_ns, const Disturbance& d_hat, WrenchTrajectory& traj) noexcept;
  /// The controller's preparation for the next step (after a step() that ran the controller;
  /// otherwise nothing). Returns its time by the stopwatch (0 without).
  double prepare() noexcept;

  /// Swap the controller (failsafe to PD). The new controller is reset on the next step.
  void set_controller(WrenchController& c) noexcept {
    ctrl_ = &c;
    needs_reset_ = true;
  }
  /// The runtime instant that is flight time 0 (take-off); controllers see stamp − origin.
  void set_time_origin(std::int64_t origin_ns) noexcept { origin_ns_ = origin_ns; }
  WrenchController& controller() noexcept { return *ctrl_; }
  const ControlTaskCounters& counters() const noexcept { return n_; }
  const hal::StateMeasurement& last_state() const noexcept { return last_; }

 private:
  WrenchController* ctrl_;
  const Reference& ref_;
  hal::StateInput& state_;
  ControlTaskParams p_;
  const hal::Clock* stopwatch_;
  std::int64_t origin_ns_{0};
  ControlTaskCounters n_;
  hal::StateMeasurement last_;
  bool needs_reset_{true};
  double prepare_t_s_{0.0};
  bool prepare_pending_{false};
};

/// True if every number in the sample is finite and the quaternion is (close to) unit.
bool state_is_finite(const RigidBodyState& x) noexcept;

}  // namespace omav::flight
