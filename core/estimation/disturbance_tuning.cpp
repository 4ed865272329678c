#include "core/estimation/disturbance_tuning.hpp"

#include <cmath>

namespace omav {

double disturbance_psd_for_time_constant(double tau_s, double q_white, double r_meas) noexcept {
  const double sigma = 1.0 / tau_s;
  const double c = q_white / r_meas;
  const double s2 = sigma * sigma;
  const double u = (s2 >= 0.5 * c) ? 0.5 * (4.0 * s2 - c) : sigma * std::sqrt(c - s2);
  return r_meas * u * u;
}

}  // namespace omav
