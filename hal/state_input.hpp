#pragma once
// HAL: state input — pose and twist from the state estimator (motion capture + IMU on the
// paper's vehicle, the simulated plant here). read_latest() is noexcept and non-blocking.
#include <cstdint>

#include "core/model/rigid_body.hpp"

namespace omav::hal {

struct StateMeasurement {
  std::int64_t stamp_ns{0};   // time the state was valid (hal::Clock time base)
  std::uint32_t seq{0};       // increments with every new sample
  bool valid{false};          // the source vouches for the sample
  RigidBodyState x;           // p_W, v_B, q_WB, w_B
};

class StateInput {
 public:
  virtual ~StateInput() = default;
  /// Copy the newest sample into out; false if there has never been one.
  virtual bool read_latest(StateMeasurement& out) noexcept = 0;
};

}  // namespace omav::hal
