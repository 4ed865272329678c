#pragma once
// hal adapters over the simulated plant: actuator output into the plant and the plant's noisy
// state samples as the state input (lock-step).
#include "hal/actuator_output.hpp"
#include "hal/state_input.hpp"
#include "sim_hal/plant/plant.hpp"

namespace omav::sim {

class SimActuatorOutput final : public hal::ActuatorOutput {
 public:
  explicit SimActuatorOutput(Plant& plant) noexcept : plant_(plant) {}
  hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override {
    plant_.set_command(cmd);
    ++writes_;
    return hal::OutputStatus::kOk;
  }
  std::uint64_t writes() const noexcept { return writes_; }

 private:
  Plant& plant_;
  std::uint64_t writes_{0};
};

/// Holds the latest sample; sample() is called by the simulation at the state rate.
class SimStateInput final : public hal::StateInput {
 public:
  explicit SimStateInput(Plant& plant) noexcept : plant_(plant) {}
  void sample() noexcept {
    latest_ = plant_.measure();
    has_ = true;
  }
  bool read_latest(hal::StateMeasurement& out) noexcept override {
    if (!has_) return false;
    out = latest_;
    return true;
  }

 private:
  Plant& plant_;
  hal::StateMeasurement latest_;
  bool has_{false};
};

}  // namespace omav::sim
