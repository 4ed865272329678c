#include "drivers/can_hal/rotor_raw_map.hpp"

#include <cmath>

namespace omav::drivers::can_hal {

int raw_for_speed(const CanActuatorParams& p, double w) noexcept {
  if (!(w > 0.0)) return 0;
  double x = (w - p.speed_min_rad_s) / (p.speed_max_rad_s - p.speed_min_rad_s);
  x = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
  return static_cast<int>(std::lround(p.raw_min + x * (p.raw_max - p.raw_min)));
}

double speed_for_raw(const CanActuatorParams& p, int raw) noexcept {
  if (raw == 0) return 0.0;
  const double x = static_cast<double>(raw - p.raw_min) / (p.raw_max - p.raw_min);
  return p.speed_min_rad_s + x * (p.speed_max_rad_s - p.speed_min_rad_s);
}

}  // namespace omav::drivers::can_hal
