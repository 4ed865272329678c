#pragma once
// omav_fc's real-time core: the NMPC thread (ControlTask, 100 Hz), the allocation/output
// thread (EKF, failsafe machine, AllocationTask or the PD failsafe, 200 Hz) and, with
// --hal sim, the plant thread (1 kHz), each a runtime::PeriodicLoop with its own SCHED_FIFO
// priority and CPU, exchanging data through TripleBuffers only.
//
// Lifecycle (as ros2_control): the constructor and start() configure (everything is
// allocated, threads created, RT attributes applied, stacks pre-faulted, loops warmed up
// disarmed); arm() arms the heap/lock monitor and then the vehicle; after that nothing in
// the real-time threads allocates, throws, locks or formats. stop() disarms (zero rotor
// commands for a while) and joins. Health is read by the caller's non-RT telemetry loop.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "app/flight/allocation_task.hpp"
#include "app/flight/control_task.hpp"
#include "app/omav_fc/exchange.hpp"
#include "app/omav_fc/guarded_output.hpp"
#include "app/omav_fc/sim_bridge.hpp"
#include "app/runtime/failsafe.hpp"
#include "app/runtime/loop_health.hpp"
#include "app/runtime/periodic_loop.hpp"
#include "app/runtime/rt_monitor.hpp"
#include "app/runtime/rt_setup.hpp"
#include "app/runtime/runtime_params.hpp"
#include "app/telemetry/run_log.hpp"
#include "core/allocation/allocator.hpp"
#include "core/control/disturbance_observer.hpp"
#include "core/control/pd_controller.hpp"

namespace omav::fc {

struct FlightSetup {
  runtime::RuntimeParams rt;
  RigidBodyParams model;
  TakeoffReference* reference{nullptr};      // scenario reference, starting at take-off
  WrenchController* controller{nullptr};     // the NMPC (or whatever --controller names)
  DisturbanceObserver* observer{nullptr};    // may be null
  PdController* pd{nullptr};                 // failsafe controller (allocation thread)
  Allocator* allocator{nullptr};
  SimWorld* sim{nullptr};                    // --hal sim
  hal::StateInput* state_input{nullptr};     // read by the allocation thread only
  hal::ActuatorOutput* actuator_output{nullptr};
  telemetry::RunLog* log{nullptr};           // capacity reserved by the caller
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
  /// Operator command (non-RT side).
  void command(runtime::Command c) noexcept {
    cmd_.store(static_cast<std::uint8_t>(c), std::memory_order_release);
  }
  /// Disarm (zero rotor commands for hold_zero_s), stop the loops, join the threads.
  void stop(double hold_zero_s);

  /// Runtime time (s since the loops' common start); CLOCK_MONOTONIC based.
  double now_s() const noexcept;
  /// CLOCK_MONOTONIC time of the runtime's t = 0.
  std::int64_t t0_ns() const noexcept { return t0_ns_; }

  ThreadInfo nmpc, alloc, simt;
  std::atomic<std::uint8_t> mode{0};      // runtime::FlightMode
  std::atomic<std::uint8_t> source{0};    // runtime::ControlSource
  std::atomic<std::uint8_t> reason{0};    // runtime::FailsafeReason
  std::atomic<std::uint32_t> transitions{0};
  std::atomic<std::uint64_t> pd_ticks{0}, hold_ticks{0}, zero_ticks{0}, nmpc_ticks{0};
  std::atomic<std::uint64_t> blocked_commands{0}, output_errors{0};
  std::atomic<std::uint64_t> nan_commands_to_hal{0};  // must stay 0 (checked after the guard)
  std::atomic<std::int32_t> nmpc_bad_streak{0};
  std::atomic<double> last_tracking_t_s{0.0};
  std::atomic<double> takeoff_s{-1.0};     // runtime time of take-off (first tracking tick)
  std::atomic<std::uint32_t> recoveries{0};
  // State samples seen by the allocation thread and what the observer made of them.
  std::atomic<std::uint64_t> samples_new{0}, samples_withheld{0};
  std::atomic<std::uint64_t> observer_accepted{0}, observer_rejected{0}, observer_late{0}, observer_resyncs{0};

  const flight::ControlTaskCounters& control_counters() const noexcept { return control_.counters(); }
  const flight::AllocationTaskCounters& allocation_counters() const noexcept { return alloc_task_.counters(); }
  std::uint64_t log_dropped() const noexcept { return log_ ? log_->dropped() : 0; }
  /// The last command that reached the HAL (read after stop()).
  const hal::ActuatorCommand& last_sent() const noexcept { return guarded_.last_sent(); }

 private:
  // The NMPC's state: the newest sample the allocation thread's observer accepted (its
  // chi-square gate, NaN and age checks), forwarded with the estimate; without an observer,
  // or before take-off, every valid sample. An outlier never becomes the NMPC's x0.
  class EstimateInput final : public hal::StateInput {
   public:
    explicit EstimateInput(runtime::TripleBuffer<StateEstimate>& b) noexcept : b_(b) {}
    bool read_latest(hal::StateMeasurement& out) noexcept override {
      b_.update();
      if (!b_.front().has_state) return false;
      out = b_.front().m;
      return true;
    }

   private:
    runtime::TripleBuffer<StateEstimate>& b_;
  };

  void thread_main(ThreadInfo& ti, const runtime::ThreadRtParams& p, int which);
  void nmpc_tick(const runtime::Tick& t) noexcept;
  void alloc_tick(const runtime::Tick& t) noexcept;
  void sim_tick(const runtime::Tick& t) noexcept;
  std::int64_t tick_time_ns(const runtime::Tick& t) const noexcept { return t.release_ns - t0_ns_; }

  FlightSetup s_;
  telemetry::RunLog* log_;
  runtime::TripleBuffer<StateEstimate> est_;
  runtime::TripleBuffer<TrajectoryMsg> traj_;
  EstimateInput est_input_;
  flight::ControlTask control_;
  GuardedOutput guarded_;
  flight::AllocationTask alloc_task_;
  runtime::FailsafeMachine fsm_;
  std::int64_t max_sample_gap_ns_;

  // NMPC thread state.
  WrenchTrajectory nmpc_traj_;
  std::int32_t nmpc_streak_{0};
  std::uint64_t nmpc_last_index_{0};
  bool nmpc_flying_{false};
  // Allocation thread state.
  TrajectoryMsg traj_in_;
  bool have_traj_{false};
  hal::StateMeasurement last_meas_;   // newest sample from the HAL (raw)
  bool have_meas_{false};
  hal::StateMeasurement gated_meas_;  // newest sample the observer accepted (controllers' x)
  bool have_gated_{false};
  bool have_seq_{false};
  std::uint32_t last_seq_{0};
  bool observer_ready_{false};
  std::int64_t ekf_t_ns_{0};  // runtime time the EKF's state refers to (its last sample)
  Wrench ekf_wrench_;         // wrench achieved since the last allocation tick
  Quat last_good_q_{Quat::Identity()};
  SimTruth truth_;
  flight::AllocationTickResult last_result_;

  std::atomic<std::uint8_t> cmd_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> ready_{0};
  std::atomic<std::int64_t> start_ns_{0};
  std::int64_t t0_ns_{0};
  std::thread threads_[3];
  int n_threads_{0};
};

}  // namespace omav::fc
