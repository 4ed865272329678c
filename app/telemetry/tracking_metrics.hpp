#pragma once
// Tracking statistics of a run, as the paper's Fig. 8 reports them: per axis (x, y, z in m;
// yaw, pitch, roll in deg) the median absolute error, the interquartile range of the signed
// error, the RMSE and the maximum absolute error; plus tilt-rate, saturation and compute-time
// figures. Computed after the run (not real-time).
#include <string>
#include <vector>

#include "app/telemetry/run_log.hpp"

namespace omav::telemetry {

struct AxisStats {
  double median_abs{0.0};
  double iqr{0.0};
  double rmse{0.0};
  double max_abs{0.0};
};

/// Geodesic angle between two attitudes, |Log(q_ref⁻¹ ⊗ q)| in [0, π] (rad).
inline double attitude_error_angle_rad(const Quat& q_ref_WB, const Quat& q_WB) noexcept {
  return quat_log(q_ref_WB.conjugate() * q_WB).norm();
}

/// Statistics of a signed error series (empty → zeros).
AxisStats axis_stats(std::vector<double> e);

struct Percentiles {
  double p50{0.0}, p99{0.0}, max{0.0};
};
Percentiles percentiles(std::vector<double> v);

struct RunMetrics {
  std::string scenario, controller;
  std::string disturbance{"default"};   // default|off
  AxisStats position[3];   // x y z [m]
  AxisStats attitude[3];   // yaw pitch roll [deg]
  // Geodesic attitude error |Log(q_ref⁻¹ ⊗ q)| [deg]: valid at any attitude (the Euler-angle
  // errors above are meaningless near ±90° pitch); iqr is of the (unsigned) angle.
  AxisStats attitude_angle;
  double max_tilt_rate_rad_s{0.0};        // demanded (commanded) tilt slew rate
  double max_tilt_rate_eq8_rad_s{0.0};    // from eq. (8)
  double max_servo_rate_rad_s{0.0};       // achieved by the servos
  double tilt_rate_limit_rad_s{0.0};
  double saturated_fraction{0.0};
  double mean_rotor_power_W{0.0};         // Σ k_m ω³ of the commanded speeds, time mean
  Percentiles compute_ms;
  std::uint64_t deadline_misses{0};
  std::uint64_t state_samples_rejected{0};  // by the observer's gate (outliers, NaN)
  std::uint64_t twist_nis_over_gate{0};     // observer twist innovations above its gate
  double twist_nis_max{0.0};                // largest twist NIS (ObserverHealth)
  std::uint64_t nmpc_not_converged{0};   // control ticks whose QP ended early (cap or budget)
  std::uint64_t nmpc_deadline_exits{0};  // ... of which the feedback time budget ended it
  double duration_s{0.0};
  std::uint64_t samples{0};
};

/// Fills the error statistics and tilt/saturation figures from the log.
void compute_tracking(const RunLog& log, int n_units, RunMetrics& m);
/// Writes metrics.json with the keys of issue 2. Throws std::runtime_error on I/O failure.
void write_metrics_json(const RunMetrics& m, const std::string& path);
/// The human-readable table printed by omav_sim.
std::string format_table(const RunMetrics& m);

}  // namespace omav::telemetry
