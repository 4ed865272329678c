#pragma once
// omav_fc's real-time shell around the flight step (app/flight/flight_step.hpp): periodic
// loops and triple buffers, nothing else. The NMPC thread (100 Hz) runs FlightStep::control,
// the allocation/output thread (200 Hz) reads the HAL state input and runs
// FlightStep::allocate (observer gating, failsafe, PD fallback, allocation, HAL write) and,
// with --hal sim, the plant thread (1 kHz) steps the simulated world. Each is a
// runtime::PeriodicLoop on the injected clock with its own SCHED_FIFO priority and CPU.
//
//   allocation → NMPC       StateEstimate      (the newest accepted sample, Δf̂, Δτ̂, take-off)
//   NMPC → allocation       TrajectoryMsg      (wrench trajectory, solver health)
//   allocation → telemetry  AllocationStatus   NMPC → telemetry  ControlStatus
// Phases (runtime.threads.*.phase_us in config/omav.yaml): plant 0; allocation stage 1
// (observe the sample, hand the estimate over) +0.3 ms; NMPC feedback +0.5 ms, plan handed
// over at once, preparation after it; allocation stage 2 (allocate with the newest plan,
// HAL write) at output_phase_us +1.1 ms: a sample reaches the actuators ~1.1 ms later.
//
// Lifecycle (as ros2_control): the constructor and start() configure (everything is
// allocated, threads created, RT attributes applied, stacks pre-faulted, loops warmed up
// disarmed); arm() (--arm auto) arms the heap/lock monitor and then the vehicle; in command
// mode arm_monitor() arms the monitor and the operator's `arm` (through the OperatorLink)
// the vehicle. After that nothing in the real-time threads allocates, throws, locks or
// formats. stop() disarms (zero rotor commands for a while) and joins. status() and
// ops_view() are for the caller's non-RT telemetry thread (their one reader).
//
// Operator commands (FlightSetup::link, app/omav_fc/operator_link.hpp): stage 2 of the
// allocation thread takes at most one per period and hands it to FlightStep::allocate
// (AllocationInput::op), whose reply goes back through the link after the tick's HAL write.
// A `kill` therefore reaches the HAL as all-zero rotor commands in the first stage 2 after it
// was queued: at most one allocation period later plus the stage's compute time (measured:
// OperatorLink::kill_to_zero()). Stage 1 does not take commands: a second allocate() in the
// same period would count a pre-arm window tick twice and step the tilt-rate limiter twice,
// and would gain only the 0.8 ms between the stages.
#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "app/faults/faulty_output.hpp"
#include "app/faults/sample_faults.hpp"
#include "app/flight/flight_step.hpp"
#include "app/omav_fc/operator_link.hpp"
#include "app/omav_fc/sim_bridge.hpp"
#include "app/runtime/loop_health.hpp"
#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/rt_clock.hpp"
#include "app/runtime/rt_monitor.hpp"
#include "app/runtime/rt_setup.hpp"
#include "app/runtime/runtime_params.hpp"
#include "hal/triple_buffer.hpp"
#include "app/telemetry/log_ring.hpp"
#include "core/nmpc/nmpc_controller.hpp"
#include "hal/time_base.hpp"

namespace omav::fc {

struct FlightSetup {
  runtime::RuntimeParams rt;
  flight::FlightStepParams step;
  flight::FlightParts parts;                  // parts.output: the HAL (or the fault wrapper)
  hal::StateInput* state_input{nullptr};      // read by the allocation thread only
  SimWorld* sim{nullptr};                     // --hal sim
  faults::SampleFaults* sample_faults{nullptr};  // may be null
  faults::FaultyOutput* faulty_output{nullptr};  // may be null (told the take-off time)
  telemetry::LogRing* log{nullptr};           // fixed size, drained by the caller's writer
  const runtime::RtClock* clock{nullptr};     // null: CLOCK_MONOTONIC
  OperatorLink* link{nullptr};                // operator commands (command mode); may be null
  // The NMPC whose predicted horizon is handed to the DDS node (predicted_path); null: none.
  const nmpc::NmpcController* horizon_source{nullptr};
};

/// What the operator's `status` shows besides AllocationStatus (allocation thread → the
/// telemetry thread, a triple buffer written every allocation tick before the status; the
/// reference position is re-evaluated every 4th tick).
struct OpsView {
  std::int64_t now_ns{0};                     // runtime time of the tick
  bool has_state{false};                      // a sample accepted for the controllers
  std::int64_t stamp_ns{0};                   // ... its stamp (runtime time)
  Vec3 p_W_m{Vec3::Zero()};
  Quat q_WB{Quat::Identity()};
  Vec3 p_ref_W_m{Vec3::Zero()};               // the mode reference at the tick's flight time
  std::int32_t ref_slot{-1};                  // trajectory slot it flies (-1: none)
};

/// What the DDS node publishes (app/omav_fc/dds_node.hpp): allocation thread → the DDS
/// thread, a triple buffer written every allocation tick (its one reader: the DDS thread).
struct OutputView {
  std::int64_t now_ns{0};                     // runtime time of the tick
  bool has_state{false};
  Quat q_WB{Quat::Identity()};                // the estimate's attitude (disturbance into the body)
  Vec3 p_ref_W_m{Vec3::Zero()};               // the mode reference (re-evaluated every 4th tick)
  Quat q_ref_WB{Quat::Identity()};
  Vec6 wrench_cmd{Vec6::Zero()};              // [f_B τ_B] commanded to the allocation (last logged)
  Disturbance d_hat;                          // Δf̂_W, Δτ̂_B
  hal::ActuatorCommand sent;                  // the command of the tick's HAL write
};

/// The NMPC's predicted horizon after a feedback (NMPC thread → the DDS thread, a triple
/// buffer written each flying control tick before the preparation shifts it).
struct HorizonView {
  static constexpr int kMaxNodes = 128;        // drivers/dds PathMsg::kMaxPoses
  int n{0};                                    // nodes x_0 .. x_N (N + 1)
  std::array<std::int64_t, kMaxNodes> stamp_ns{};  // runtime time of each node
  std::array<RigidBodyState, kMaxNodes> x{};
};

/// Per-thread record for the report.
struct ThreadInfo {
  runtime::LoopHealth health;
  runtime::RtThreadSlot slot;
  runtime::ThreadRtReport rt_report;
};

class FlightRuntime {
 public:
  explicit FlightRuntime(const FlightSetup& s);
  ~FlightRuntime();

  /// Configure: create the threads (RT setup, pre-fault), run them disarmed for warmup_s.
  void start(double warmup_s);
  /// Arm the heap/lock monitor, then arm and start tracking (waits until tracking).
  /// Returns false if the vehicle refused to arm within timeout_s.
  bool arm(double timeout_s);
  /// Command mode: arm the heap/lock monitor only (the operator arms the vehicle).
  void arm_monitor() noexcept { runtime::rt_monitor::arm(); }
  /// Operator command (non-RT side), consumed by the next allocation tick.
  void command(flight::Command c) noexcept { cmd_.store(static_cast<std::uint8_t>(c), std::memory_order_release); }
  /// Disarm (zero rotor commands for hold_zero_s), stop the loops, join the threads.
  void stop(double hold_zero_s);

  /// The newest status of both halves. Telemetry (main) thread only: it is the one reader.
  const flight::FlightStatus& status() noexcept;
  /// The newest OpsView. Telemetry (main) thread only.
  const OpsView& ops_view() noexcept;
  /// The newest OutputView (false: none new since the last call). DDS thread only: its one reader.
  bool read_output_view(OutputView& out) noexcept { return output_view_.read(out); }
  /// The newest HorizonView (false: none new). DDS thread only: its one reader.
  bool read_horizon(HorizonView& out) noexcept { return horizon_.read(out); }
  /// Runtime time of the newest take-off (-1: none yet); any thread (the DDS mocap's fault).
  const std::atomic<std::int64_t>& takeoff_ns() const noexcept { return takeoff_pub_; }
  /// Trajectory slots the flight step may still read (newest tick; any thread).
  std::uint32_t slots_in_use() const noexcept { return slots_in_use_.load(std::memory_order_acquire); }
  /// Runtime time now (s since the loops' common start).
  double now_s() const noexcept;
  /// Where the runtime's t = 0 lies on the clock (valid after start()).
  const hal::TimeBase& time_base() const noexcept { return time_; }
  std::uint64_t log_dropped() const noexcept { return log_ ? log_->dropped() : 0; }
  /// The last command that reached the HAL (read after stop()).
  const hal::ActuatorCommand& last_sent() const noexcept { return step_.last_sent(); }

  ThreadInfo nmpc, alloc, simt;
  /// Sample stamp → HAL write of the first command computed from a plan made from that
  /// sample (allocation thread writes, telemetry reads).
  runtime::LatencyHistogram sample_to_actuation;
  /// Sample stamp → the NMPC tick that used it as x0 (TrajectoryMsg: published_ns −
  /// x0_stamp_ns), recorded by the allocation thread for each new plan; with --state dds the
  /// odometry publication → its use as the NMPC's x0.
  runtime::LatencyHistogram sample_to_x0;

 private:
  void thread_main(ThreadInfo& ti, const runtime::ThreadRtParams& p, int which);
  void nmpc_tick(const runtime::Tick& t) noexcept;
  void alloc_observe_tick(const runtime::Tick& t) noexcept;
  void alloc_output_tick(const runtime::Tick& t) noexcept;
  bool read_sample(hal::StateMeasurement& m) noexcept;
  std::int64_t now_rt() const noexcept { return time_.runtime_from_monotonic(clock_.now_ns()); }
  void sim_tick(const runtime::Tick& t) noexcept;
  void publish_horizon(std::int64_t takeoff_ns) noexcept;

  FlightSetup s_;
  const runtime::RtClock& clock_;
  telemetry::LogRing* log_;
  flight::FlightStep step_;
  hal::TripleBuffer<flight::StateEstimate> est_;
  hal::TripleBuffer<flight::TrajectoryMsg> traj_;
  hal::TripleBuffer<flight::AllocationStatus> alloc_status_;
  hal::TripleBuffer<flight::ControlStatus> control_status_;
  hal::TripleBuffer<OpsView> ops_view_;
  hal::TripleBuffer<OutputView> output_view_;
  hal::TripleBuffer<HorizonView> horizon_;
  flight::FlightStatus status_;  // telemetry thread's copy
  OpsView ops_view_copy_;        // telemetry thread's copy
  hal::TimeBase time_;

  // NMPC thread state.
  std::uint64_t nmpc_last_index_{0};
  // Allocation thread state.
  flight::TrajectoryMsg traj_in_;
  bool flying_{false};
  std::int64_t takeoff_ns_{0};
  flight::PlantTruth truth_;
  flight::OperatorCommand op_;
  std::uint64_t alloc_ticks_{0};
  Vec3 ref_view_W_m_{Vec3::Zero()};
  Quat ref_view_q_WB_{Quat::Identity()};
  Vec6 wrench_view_{Vec6::Zero()};
  std::atomic<std::uint32_t> slots_in_use_{0};
  std::atomic<std::int64_t> takeoff_pub_{-1};

  std::atomic<std::uint8_t> cmd_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> ready_{0};
  std::atomic<std::int64_t> start_ns_{0};
  std::thread threads_[3];
  int n_threads_{0};
};

}  // namespace omav::fc
