#pragma once
// --hal sim for omav_fc: the plant stepped by its own thread against the wall clock, with
// HAL adapters that hand samples and commands across threads through TripleBuffers (the
// plant itself is touched by the sim thread only). Fault injection for the failsafe tests
// lives here too. All *_rt functions are noexcept, never block and never allocate.
#include <atomic>
#include <cstdint>

#include "app/omav_fc/exchange.hpp"
#include "app/runtime/triple_buffer.hpp"
#include "hal/actuator_output.hpp"
#include "hal/state_input.hpp"
#include "sim_hal/plant/plant.hpp"

namespace omav::fc {

/// Faults switched on at a flight time (s since take-off; < 0 = never).
struct FaultPlan {
  double state_stale_at_s{-1.0};      // the state input stops delivering new samples
  double state_nan_at_s{-1.0};        // samples carry NaN position
  double state_jump_at_s{-1.0};       // from then on, 2 samples (one NMPC period, so the NMPC
  double state_jump_m{10.0};          // would read one) are off by state_jump_m in x
  double actuator_error_at_s{-1.0};   // the actuator output reports bus errors
  double cpu_freeze_at_s{-1.0};       // the sim thread busy-waits cpu_freeze_ms on its CPU (the
  double cpu_freeze_ms{100.0};        // allocation's too): a frozen virtual CPU, as the dev VM does
  double nmpc_fail_at_s{-1.0};        // the wrench controller reports failure
};

class SimWorld {
 public:
  SimWorld(sim::Plant& plant, double state_rate_hz, const FaultPlan& faults) noexcept;

  /// Sim thread: step the plant until plant time + take-off time reaches t_ns (runtime time),
  /// applying the newest command, publishing state samples at the state rate and the truth.
  /// Before take-off the world is frozen in its initial (hover) state and its samples are
  /// stamped with the current time, so the vehicle can be armed where the scenario starts.
  void advance_to_rt(std::int64_t t_ns) noexcept;
  /// Allocation thread, once: the vehicle takes off. Plant time 0 is put on the state-sample
  /// grid of the runtime clock at or before t_ns (so samples fall at phase 0 of each sample
  /// period, where the thread phases expect them); returns that runtime time.
  std::int64_t release_rt(std::int64_t t_ns) noexcept {
    const std::int64_t to = t_ns - t_ns % state_period_ns_;
    takeoff_ns_.store(to, std::memory_order_release);
    return to;
  }

  /// HAL state input (read by exactly one thread: the allocation thread).
  hal::StateInput& state_input() noexcept { return state_in_; }
  /// HAL actuator output (written by exactly one thread: the allocation thread).
  hal::ActuatorOutput& actuator_output() noexcept { return act_out_; }
  /// Newest truth (read by the allocation thread for the log).
  bool read_truth_rt(SimTruth& out) noexcept { return truth_.read(out); }

  std::uint64_t steps() const noexcept { return steps_.load(std::memory_order_relaxed); }
  std::uint64_t samples() const noexcept { return samples_.load(std::memory_order_relaxed); }
  const sim::Plant& plant() const noexcept { return plant_; }  // only after the threads stop

 private:
  class StateIn final : public hal::StateInput {
   public:
    explicit StateIn(runtime::TripleBuffer<hal::StateMeasurement>& b) noexcept : b_(b) {}
    bool read_latest(hal::StateMeasurement& out) noexcept override;

   private:
    runtime::TripleBuffer<hal::StateMeasurement>& b_;
    bool has_{false};
  };
  class ActOut final : public hal::ActuatorOutput {
   public:
    ActOut(runtime::TripleBuffer<hal::ActuatorCommand>& b, const std::atomic<std::int64_t>& now_ns,
           double error_at_s) noexcept
        : b_(b), now_ns_(now_ns), error_at_s_(error_at_s) {}
    hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override;

   private:
    runtime::TripleBuffer<hal::ActuatorCommand>& b_;
    const std::atomic<std::int64_t>& now_ns_;
    double error_at_s_;
  };

  sim::Plant& plant_;
  FaultPlan faults_;
  std::int64_t state_period_ns_;
  std::int64_t next_sample_ns_{0};   // plant time of the next sample
  std::int64_t next_paused_ns_{0};   // runtime time of the next sample while frozen
  std::int64_t offset_ns_{0};        // runtime time = plant time + offset
  bool released_{false};
  int jump_samples_left_{2};
  bool freeze_done_{false};
  std::atomic<std::int64_t> takeoff_ns_{-1};
  runtime::TripleBuffer<hal::StateMeasurement> meas_;
  runtime::TripleBuffer<hal::ActuatorCommand> cmd_;
  runtime::TripleBuffer<SimTruth> truth_;
  std::atomic<std::int64_t> plant_now_ns_{0};
  std::atomic<std::uint64_t> steps_{0};
  std::atomic<std::uint64_t> samples_{0};
  StateIn state_in_;
  ActOut act_out_;
};

}  // namespace omav::fc
