#pragma once
// omav_fc's ROS 2 / DDS node (issue 13; docs/ros2-wire.md "In omav_fc"): two non-real-time
// threads of omav_fc (on dds.cpu, never attached to the heap/lock monitor; the io thread at
// SCHED_FIFO dds.fifo_priority, below the RT threads, the command thread SCHED_OTHER) around
// drivers/dds. Cyclone allocates and locks inside every take and write, so nothing of it runs
// on the allocation or NMPC threads; what crosses over is fixed-size and lock-free:
//   io thread       odometry: DdsStateInput::poll → its wait-free LatestSlot, read by the
//                   allocation thread through state_input() (stamps onto runtime time);
//                   outputs: FlightRuntime::read_output_view (a TripleBuffer the allocation
//                   thread writes each tick), FlightRuntime::read_horizon (the NMPC's
//                   predicted nodes, written each flying control tick) and the telemetry
//                   thread's status snapshot,
//                   written at dds.rates_hz.
//   command thread  command/operator (the omav_ctl grammar), command/pose (→ goto),
//                   command/trajectory (→ a trajectory slot, then track): each goes through
//                   the hooks into the same path as the operator socket (OperatorLink's
//                   lock-free rings); the reply text goes out on command/reply.
// Lifecycle: the constructor (start-up) creates the participant, every endpoint, the fixed
// messages and the trajectory conversion buffer (8192 samples); bind() gives the runtime's
// time base once FlightRuntime::start() set it; start()/stop() run and join the threads.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/config/dds_config.hpp"
#include "app/flight/operator_command.hpp"
#include "app/omav_fc/dds_thread_cpu.hpp"
#include "app/ops/status_text.hpp"
#include "core/reference/sampled_trajectory.hpp"
#include "hal/state_input.hpp"
#include "hal/time_base.hpp"

namespace omav::fc {

struct OutputView;
struct HorizonView;

struct DdsNodeHooks {
  /// An operator command (goto from command/pose, or a line of command/operator): the
  /// socket's path. May throw ops::HandlerUnavailable (its text goes into the reply).
  std::function<flight::CommandReply(const flight::OperatorCommand&)> command;
  /// track a trajectory received on command/trajectory: load samples[0..n) into a free slot
  /// (named `name` in messages), then `track` it from t0 (runtime ns; INT64_MIN: now).
  std::function<flight::CommandReply(const std::string& name, const TrajectorySample* samples, std::size_t n,
                                     SampleColumns columns, std::int64_t t0_ns)>
      track;
  /// The telemetry thread's status snapshot (as `omav_ctl status` shows it).
  std::function<ops::StatusSnapshot()> status;
  /// The allocation thread's newest OutputView (false: none new). io thread only.
  std::function<bool(OutputView&)> output_view;
  /// The NMPC thread's newest HorizonView (false: none new, or no NMPC). io thread only.
  std::function<bool(HorizonView&)> horizon;
};

/// The calling thread to SCHED_FIFO at priority (0: left as it is); false (errno kept) if refused.
bool set_dds_thread_fifo(int priority) noexcept;

struct DdsNodeCounters {
  std::atomic<std::uint64_t> operator_lines{0}, poses{0}, trajectories{0}, accepted{0}, refused{0},
      replies_not_written{0}, writes_failed{0}, pin_refused{0};
  std::atomic<std::uint64_t> status_sent{0}, reference_sent{0}, wrench_sent{0}, disturbance_sent{0},
      actuators_sent{0}, path_sent{0};
};

class DdsNode {
 public:
  /// Start-up: joins cfg.domain_id (Cyclone reads CYCLONEDDS_URI now), creates every
  /// endpoint. odometry_as_state: odometry becomes state_input(). Throws on a DDS error.
  DdsNode(const config::DdsConfig& cfg, bool odometry_as_state, DdsNodeHooks hooks);
  ~DdsNode();
  DdsNode(const DdsNode&) = delete;
  DdsNode& operator=(const DdsNode&) = delete;

  /// Odometry as the allocation thread's hal::StateInput (null unless odometry_as_state):
  /// read_latest() is noexcept, wait-free, heap-free; stamps are converted from
  /// CLOCK_MONOTONIC to runtime time with the time base given to bind().
  hal::StateInput* state_input() noexcept;
  /// The runtime's time base (after FlightRuntime::start(), before start()).
  void bind(const hal::TimeBase& tb) noexcept;
  void start();
  void stop();

  const DdsNodeCounters& counters() const noexcept { return c_; }
  /// runtime.json "dds": the topics' counters, the odometry input's, the sender clock, and
  /// "cpu": the io and command threads' CPU (total and per wake-up, after stop()) and the CPU
  /// seconds of Cyclone's own threads by name.
  nlohmann::json summary() const;

 private:
  struct Impl;
  void io_loop();
  void command_loop();
  void pin(int cpu, const char* name);  // the calling thread to dds.cpu; counted, warned if refused
  std::unique_ptr<Impl> impl_;
  DdsNodeCounters c_;
  ThreadCpuMeter io_cpu_, cmd_cpu_;
  std::atomic<bool> stop_{false};
  std::thread io_, cmd_;
};

}  // namespace omav::fc
