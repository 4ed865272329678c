#pragma once
// What the two halves of the flight step hand each other, and the status they publish.
// Plain fixed-size data: omav_fc passes them through TripleBuffers between its threads,
// omav_sim passes them directly in lock-step.
//   allocation half → control half : StateEstimate (FlightStep::estimate())
//   control half    → allocation   : TrajectoryMsg (FlightStep::control())
//   allocation half → telemetry    : AllocationStatus;  control half → telemetry: ControlStatus
#include <cstdint>

#include "app/flight/allocation_task.hpp"
#include "app/flight/control_task.hpp"
#include "app/flight/failsafe.hpp"
#include "app/flight/mode_machine.hpp"
#include "app/flight/mode_reference.hpp"
#include "core/control/disturbance_observer.hpp"
#include "core/control/wrench_controller.hpp"
#include "hal/state_input.hpp"

namespace omav::flight {

struct StateEstimate {
  hal::StateMeasurement m;      // newest sample the observer accepted (runtime-time stamp)
  Disturbance d_hat;            // Δf̂_W, Δτ̂_B (zero without an observer or before take-off)
  bool has_state{false};
  bool flying{false};           // taken off and not disarmed since
  std::int64_t takeoff_ns{0};   // runtime time of take-off (flight time 0)
  std::uint32_t flight{0};      // take-off count: a new value resets the control half
  ModeReference ref;            // the reference the modes fly (flight time), as the
                                // allocation half has it (app/flight/mode_reference.hpp)
};

struct TrajectoryMsg {
  WrenchTrajectory traj;        // times in flight time of `flight`
  ControllerStatus status{ControllerStatus::kOk};
  std::int32_t bad_streak{0};   // consecutive control cycles missed, overrun or failed
  std::uint64_t tick{0};        // control ticks so far
  std::int64_t published_ns{0}; // runtime time of the control tick
  std::uint32_t flight{0};      // the take-off it belongs to (0: none yet)
  std::int64_t x0_stamp_ns{-1}; // runtime stamp of the state sample `traj` was planned from
  std::uint32_t ref_gen{0};     // generation of the ModeReference it planned with ...
  std::int32_t ref_slot{-1};    // ... and the trajectory slot that one reads (-1: none)
};

/// The allocation half's view, one snapshot per allocation tick.
struct AllocationStatus {
  std::int64_t now_ns{0};
  FlightMode mode{FlightMode::kDisarmed};  // the supervisor's (app/flight/failsafe.hpp)
  Mode flight_mode{Mode::kDisarmed};       // the flight mode (app/flight/mode_machine.hpp)
  ModeCause mode_cause{ModeCause::kNone};  // why the mode machine last changed it by itself
  ReferenceKind reference{ReferenceKind::kHold};
  std::uint32_t mode_changes{0};
  std::uint32_t prearm_failures{0};        // PrearmCheck bits failing at this tick
  std::uint64_t commands_accepted{0}, commands_refused{0};  // operator commands
  int plan_evaluations{0};                 // reference evaluations of the last plan
  std::uint32_t slots_in_use{0};           // trajectory slots either half may still read
  bool state_degraded{false};
  ControlSource source{ControlSource::kZero};
  FailsafeReason reason{FailsafeReason::kNone};
  std::uint32_t transitions{0};
  std::uint32_t recoveries{0};
  std::uint32_t rejected_commands{0};
  bool flying{false};
  std::int64_t takeoff_ns{0};
  std::uint32_t flight{0};
  std::int32_t nmpc_bad_streak{0};          // as the failsafe saw it (silence included)
  std::int64_t last_nmpc_ns{-1};            // runtime time of the last tick flown on the NMPC
  // Ticks per output source since start.
  std::uint64_t nmpc_ticks{0}, pd_ticks{0}, hold_ticks{0}, idle_ticks{0}, zero_ticks{0};
  // Output guard (app/flight/guarded_output.hpp).
  std::uint64_t blocked_commands{0};        // non-finite commands replaced before the HAL
  std::uint64_t output_errors{0};           // HAL write errors
  std::uint64_t nan_commands_to_hal{0};     // must stay 0
  // State samples seen by observe() and what became of them.
  std::uint64_t samples_new{0};             // new sequence numbers
  std::uint64_t samples_withheld{0};        // not forwarded to the controllers (sum of below)
  std::uint64_t withheld_invalid{0};        // invalid flag, non-finite, non-unit quaternion
  std::uint64_t withheld_stale{0};          // older than the age rule on arrival
  std::uint64_t withheld_future{0};         // stamped in the future beyond the tolerance
  std::uint64_t withheld_gate{0};           // pose refused by the observer's gate
  ObserverHealth observer;
  AllocationTaskCounters allocation;
};

/// The control half's view, one snapshot per control tick.
struct ControlStatus {
  std::int64_t now_ns{0};
  ControlTaskCounters counters;
  ControllerStatus last_status{ControllerStatus::kOk};
  std::int32_t bad_streak{0};
  std::uint64_t missed{0};                  // control ticks reported missed by the shell
  std::uint64_t overruns{0};                // ticks that ended after their deadline
  std::uint64_t refused_inputs{0};          // flying ticks whose state the control step refused
};

struct FlightStatus {
  AllocationStatus alloc;
  ControlStatus control;
};

}  // namespace omav::flight
