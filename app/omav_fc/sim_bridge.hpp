#pragma once
// --hal sim for omav_fc: the plant stepped by its own thread against the clock, with HAL
// adapters that hand samples and commands across threads through TripleBuffers (the plant
// itself is touched by the sim thread only). The cpu-freeze fault lives here (it must hold
// the sim thread's CPU); the other faults are the shared ones of app/faults. All *_rt
// functions are noexcept, never block and never allocate.
#include <atomic>
#include <cstdint>

#include "app/faults/fault_plan.hpp"
#include "app/flight/log_sample.hpp"
#include "hal/triple_buffer.hpp"
#include "hal/actuator_output.hpp"
#include "hal/state_input.hpp"
#include "sim_hal/plant/plant.hpp"

namespace omav::fc {

class SimWorld {
 public:
  SimWorld(sim::Plant& plant, double state_rate_hz, const faults::FaultPlan& faults) noexcept;

  /// Sim thread: step the plant until plant time + take-off time reaches t_ns (runtime time),
  /// applying the newest command, publishing state samples at the state rate and the truth.
  /// Before take-off the world is frozen in its initial (hover) state and its samples are
  /// stamped with the current time, so the vehicle can be armed where the scenario starts.
  void advance_to_rt(std::int64_t t_ns) noexcept;
  /// Allocation thread, once: the vehicle took off at runtime time to_ns (the flight step
  /// floors it to this world's sample grid, FlightStepParams::takeoff_grid_ns, so samples
  /// fall at phase 0 of each sample period, where the thread phases expect them).
  void release_at(std::int64_t to_ns) noexcept {
    std::int64_t unset = -1;
    takeoff_ns_.compare_exchange_strong(unset, to_ns, std::memory_order_acq_rel);
  }
  /// Command mode (omav_fc without --arm auto), before the threads start: the world runs from
  /// runtime time 0 (plant time = runtime time), not frozen: the vehicle waits on the ground
  /// (PlantParams::ground), is armed, takes off, lands and takes off again in one world. The
  /// take-off instants the flight step reports (release_at) change nothing then.
  void run_from_start() noexcept { takeoff_ns_.store(0, std::memory_order_release); }
  std::int64_t state_period_ns() const noexcept { return state_period_ns_; }

  /// HAL state input (read by exactly one thread: the allocation thread).
  hal::StateInput& state_input() noexcept { return state_in_; }
  /// HAL actuator output (written by exactly one thread: the allocation thread).
  hal::ActuatorOutput& actuator_output() noexcept { return act_out_; }
  /// Newest truth (read by the allocation thread for the log).
  bool read_truth_rt(flight::PlantTruth& out) noexcept { return truth_.read(out); }

  std::uint64_t steps() const noexcept { return steps_.load(std::memory_order_relaxed); }
  std::uint64_t samples() const noexcept { return samples_.load(std::memory_order_relaxed); }
  const sim::Plant& plant() const noexcept { return plant_; }  // only after the threads stop

 private:
  class StateIn final : public hal::StateInput {
   public:
    explicit StateIn(hal::TripleBuffer<hal::StateMeasurement>& b) noexcept : b_(b) {}
    bool read_latest(hal::StateMeasurement& out) noexcept override;

   private:
    hal::TripleBuffer<hal::StateMeasurement>& b_;
    bool has_{false};
  };
  class ActOut final : public hal::ActuatorOutput {
   public:
    explicit ActOut(hal::TripleBuffer<hal::ActuatorCommand>& b) noexcept : b_(b) {}
    hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override;

   private:
    hal::TripleBuffer<hal::ActuatorCommand>& b_;
  };

  sim::Plant& plant_;
  faults::FaultPlan faults_;
  std::int64_t state_period_ns_;
  std::int64_t next_sample_ns_{0};   // plant time of the next sample
  std::int64_t next_paused_ns_{0};   // runtime time of the next sample while frozen
  std::int64_t offset_ns_{0};        // runtime time = plant time + offset
  bool released_{false};
  bool freeze_done_{false};
  std::atomic<std::int64_t> takeoff_ns_{-1};
  hal::TripleBuffer<hal::StateMeasurement> meas_;
  hal::TripleBuffer<hal::ActuatorCommand> cmd_;
  hal::TripleBuffer<flight::PlantTruth> truth_;
  std::atomic<std::uint64_t> steps_{0};
  std::atomic<std::uint64_t> samples_{0};
  StateIn state_in_;
  ActOut act_out_;
};

}  // namespace omav::fc
