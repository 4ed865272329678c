#pragma once
// Messages exchanged between omav_fc's threads through TripleBuffers (single writer each).
//   sim thread   → allocation thread : hal::StateMeasurement (the HAL state input), SimTruth
//   allocation   → sim thread        : hal::ActuatorCommand (the HAL actuator output)
//   sim thread   → NMPC thread       : hal::StateMeasurement (its own reader of the HAL state)
//   allocation   → NMPC thread       : StateEstimate (EKF disturbance; the state sample too,
//                                      used when the HAL has no second reader)
//   NMPC thread  → allocation        : TrajectoryMsg (wrench trajectory, solver health)
// Where the EKF runs: inside the 200 Hz allocation loop (it predicts with the wrench
// commanded at every allocation tick and fuses each new state sample as it arrives); no fourth
// thread is needed. The NMPC reads the state straight from the HAL 0.2 ms after the sample
// (phases: plant 0, NMPC +0.2 ms, allocation +1.5 ms), so sample → actuation is ~1.5 ms
// instead of a full allocation period; Δf̂, Δτ̂ are at most one allocation tick older.
#include <array>
#include <cstdint>

#include "core/control/wrench_controller.hpp"
#include "hal/actuator_output.hpp"
#include "hal/state_input.hpp"

namespace omav::fc {

struct StateEstimate {
  hal::StateMeasurement m;      // as read from the HAL (stamp in the runtime time base)
  Disturbance d_hat;            // Δf̂_W, Δτ̂_B (zero without an observer)
  bool has_state{false};
};

struct TrajectoryMsg {
  WrenchTrajectory traj;
  ControllerStatus status{ControllerStatus::kOk};
  std::int32_t bad_streak{0};   // consecutive NMPC cycles overrun or failed
  std::uint64_t tick{0};
  std::int64_t published_ns{0}; // runtime time of publication
};

/// Ground truth of the simulated plant, for the log only (never used for control).
struct SimTruth {
  double t_s{0.0};
  RigidBodyState x;
  std::array<double, kMaxTiltUnits> tilt_rad{};
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s{};
  Disturbance d;
};

}  // namespace omav::fc
