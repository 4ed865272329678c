#pragma once
// The flight step: everything between a state sample and an actuator command, the same object
// in omav_sim (called in lock-step) and omav_fc (called from its real-time threads). No
// clock, thread, heap or lock inside: every call takes `now` (runtime time, hal/time_base.hpp)
// and its inputs and returns its outputs.
//
//   allocation half (200 Hz; one thread):
//     observe(now, sample)   each state sample: validity, the one age rule, EKF gating with
//                            resync after a gap (eq. 16-19); accepted samples → estimate()
//     allocate(now, in)      failsafe machine, output source (NMPC trajectory, PD fallback,
//                            hover hold, idle, zero), allocation (eq. 6-8), guarded HAL
//                            write, EKF input, status snapshot, one log sample
//   control half (100 Hz; one thread, may differ from the allocation's):
//     control(now, estimate) the wrench controller's feedback (NMPC eq. 9-15) on the newest
//                            accepted sample → TrajectoryMsg (hand it over, then:)
//     prepare_control()      the controller's preparation for the next tick
// The halves share no mutable state: they talk only through StateEstimate and TrajectoryMsg
// (app/flight/flight_messages.hpp), so omav_fc passes those through triple buffers.
// Take-off is decided in allocate(), on the first tick the failsafe machine hands control to
// the NMPC; flight time 0 is the next allocation tick, floored to takeoff_grid_ns (so in
// lock-step the control half plans for it from the sample taken then). Until the first plan
// of the flight arrives the allocation holds the hover wrench.
#include <cstdint>

#include "app/flight/allocation_task.hpp"
#include "app/flight/control_task.hpp"
#include "app/flight/failsafe.hpp"
#include "app/flight/flight_messages.hpp"
#include "app/flight/guarded_output.hpp"
#include "app/flight/log_sample.hpp"
#include "app/flight/mode_machine.hpp"
#include "app/flight/mode_params.hpp"
#include "app/flight/operator_command.hpp"
#include "app/flight/sample_window.hpp"
#include "app/flight/trajectory_slots.hpp"
#include "app/flight/state_age.hpp"
#include "core/allocation/allocator.hpp"
#include "core/control/disturbance_observer.hpp"
#include "core/control/wrench_controller.hpp"
#include "hal/actuator_output.hpp"
#include "hal/clock.hpp"
#include "hal/state_input.hpp"

namespace omav::flight {

/// The degraded-state rule judges a window only from this many new samples on.
inline constexpr std::uint32_t kDegradedMinSamples = 20;

struct FlightStepParams {
  double control_period_s{0.01};
  double allocation_period_s{0.005};
  FailsafeParams failsafe;
  RigidBodyParams model;               // hover wrench before the first trajectory, hover hold
  int max_sample_gap_periods{4};       // a longer gap between samples: EKF resync
  std::int64_t takeoff_grid_ns{0};     // take-off instant floored to this grid (a simulated world's
                                       // sample period, so samples fall on its phase); 0: none
  ModeParams modes;                    // flight modes (config `flight:`), bounds from the NMPC's
};

/// The parts the step drives (owned by the caller, configured at start-up).
struct FlightParts {
  WrenchController* controller{nullptr};  // control half (NMPC or what --controller names)
  DisturbanceObserver* observer{nullptr};  // allocation half; may be null
  WrenchController* pd{nullptr};           // allocation half: failsafe controller
  Allocator* allocator{nullptr};
  const Reference* reference{nullptr};     // the scenario (legacy Command::kTrack), flight time; may be null
  hal::ActuatorOutput* output{nullptr};    // the HAL (behind the step's output guard)
  const hal::Clock* stopwatch{nullptr};    // compute-time measurement only; may be null
  const TrajectorySlots* slots{nullptr};   // `track` trajectories (may be null: track refused)
};

/// What the allocation half gets each tick besides `now`.
struct AllocationInput {
  const hal::StateMeasurement* sample{nullptr};  // newest from the HAL (null: none / already observed)
  const TrajectoryMsg* trajectory{nullptr};      // newest from the control half (null: none new)
  Command command{Command::kNone};               // shell command (kArm; kTrack = fly the scenario;
                                                 // kDisarm), consumed this tick
  const OperatorCommand* op{nullptr};            // operator command (omav_ctl, mission), this tick
  bool actuators_answering{true};                // the HAL hears its actuators (pre-arm)
  bool shutdown{false};                          // SIGINT/SIGTERM
  // When the inputs were read (the shell's clock after the HAL read), for the age rule: a
  // tick that runs late must not find a sample stamped after its scheduled `now` "in the
  // future". INT64_MIN: at `now` (lock-step).
  std::int64_t read_ns{INT64_MIN};
};

struct AllocationOutput {
  AllocationTickResult tick;     // command written, wrench, applied ẇ, allocation result
  ControlSource source{ControlSource::kZero};
  bool took_off{false};          // this tick was the take-off (status.takeoff_ns)
  // First tick applying a new NMPC plan: the stamp of the sample it was planned from (the
  // shell measures sample-to-actuation latency from it); -1 otherwise.
  std::int64_t plan_x0_stamp_ns{-1};
  bool replied{false};           // `op` was given: its reply
  CommandReply reply;
  bool log_valid{false};         // flying: `log` is this tick's log.csv row
  LogSample log;
  AllocationStatus status;
};

/// The shell's view of one control tick's timing (omav_sim: all defaults).
struct ControlTiming {
  bool missed{false};            // the shell's loop skipped a period before this tick
  std::int64_t deadline_ns{INT64_MAX};  // stopwatch time by which the tick must end
};

struct ControlOutput {
  TrajectoryMsg msg;
  ControlTickResult tick;
  ControlStatus status;
};

class FlightStep {
 public:
  /// Start-up: everything is allocated here; the calls below never allocate.
  FlightStep(const FlightStepParams& p, const FlightParts& parts) noexcept;

  // ---- allocation half --------------------------------------------------------------------
  /// A state sample read from the HAL at read_ns (repeats of the same seq are ignored).
  void observe(std::int64_t read_ns, const hal::StateMeasurement& sample) noexcept;
  /// What the control half flies on (after this tick's observe()).
  StateEstimate estimate() const noexcept;
  /// One allocation tick (observes in.sample first if given).
  AllocationOutput allocate(std::int64_t now_ns, const AllocationInput& in) noexcept;

  // ---- control half -------------------------------------------------------------------------
  /// The controller's feedback on the newest accepted sample: the plan, ready to hand over.
  ControlOutput control(std::int64_t now_ns, const StateEstimate& est, const ControlTiming& timing = {}) noexcept;
  /// After control() and the hand-over of its plan: the controller prepares the next step
  /// (RTI preparation, off the sample-to-actuation path). Returns its stopwatch time (s).
  double prepare_control() noexcept { return control_.prepare(); }

  const FlightStepParams& params() const noexcept { return p_; }
  const StateAgeRule& age_rule() const noexcept { return age_; }
  /// The last command that reached the HAL (allocation half).
  const hal::ActuatorCommand& last_sent() const noexcept { return guarded_.last_sent(); }
  const ModeMachine& modes() const noexcept { return mode_; }

 private:
  // The control half's state input: the estimate handed to control().
  class EstimateInput final : public hal::StateInput {
   public:
    bool read_latest(hal::StateMeasurement& out) noexcept override {
      if (!has_) return false;
      out = m_;
      return true;
    }
    void set(const StateEstimate& e) noexcept {
      has_ = e.has_state;
      m_ = e.m;
    }

   private:
    hal::StateMeasurement m_;
    bool has_{false};
  };

  void take_off(std::int64_t now_ns) noexcept;
  std::uint32_t prearm_failures(std::int64_t read_ns, const AllocationInput& in) const noexcept;
  bool state_degraded() const noexcept;
  std::int32_t control_bad_streak(std::int64_t now_ns) const noexcept;
  AllocationTickResult output(ControlSource src, std::int64_t now_ns, double t_flight) noexcept;
  void fill_log(double t_flight, const AllocationTickResult& r, LogSample& s) const noexcept;
  Disturbance d_hat() const noexcept;  // the observer's estimate (zero before take-off / without one)

  FlightStepParams p_;
  FlightParts parts_;
  StateAgeRule age_;
  std::int64_t control_period_ns_;
  std::int64_t max_sample_gap_ns_;

  // Allocation half.
  GuardedOutput guarded_;
  AllocationTask alloc_task_;
  FailsafeMachine fsm_;
  hal::StateMeasurement raw_;         // newest sample received
  bool have_raw_{false};
  bool raw_ok_{false};                // ... and it is valid and finite
  hal::StateMeasurement gated_;       // newest sample accepted for the controllers
  bool have_gated_{false};
  Quat last_good_q_{Quat::Identity()};
  bool observer_ready_{false};
  std::int64_t ekf_t_ns_{0};          // runtime time the EKF state refers to (its last sample)
  Wrench ekf_wrench_;                 // wrench achieved since the last allocation tick
  TrajectoryMsg traj_in_;
  bool have_traj_{false};
  bool flying_{false};
  std::int64_t takeoff_ns_{0};
  std::uint32_t flight_{0};
  Wrench last_w_cmd_;
  AllocationStatus st_;
  ModeMachine mode_;
  SampleWindow prearm_window_, degraded_window_;
  int rest_ticks_{SampleWindow::kMaxTicks};  // ticks since the gated sample last moved (prearm)
  std::uint32_t tick_new_{0}, tick_withheld_{0};  // this tick's samples (observe())
  std::uint32_t ref_gen_seen_{0};
  std::uint32_t pending_slots_{0};    // slots of references not yet acknowledged by the control half
  std::uint32_t ctrl_ack_gen_{0};     // newest reference generation the control half planned with
  std::int32_t ctrl_ack_slot_{-1};

  // Control half.
  ModeReference ctrl_ref_;            // the reference of the newest estimate
  EstimateInput est_input_;
  ControlTask control_;
  WrenchTrajectory ctrl_traj_;
  std::uint32_t ctrl_flight_{0};
  std::int32_t ctrl_streak_{0};
  std::int64_t ctrl_x0_stamp_ns_{-1};
  std::int64_t applied_x0_stamp_ns_{-1};  // allocation half: newest plan applied
  ControlStatus cst_;
};

}  // namespace omav::flight
