#pragma once
// HAL: a monotonic clock, injected so the simulation runs in lock-step.
#include <cstdint>

namespace omav::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() const noexcept = 0;
};

inline double ns_to_s(std::int64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }
inline std::int64_t s_to_ns(double s) noexcept { return static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace omav::hal
