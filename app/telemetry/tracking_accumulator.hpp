#pragma once
// compute_tracking without the samples in memory: the samples are offered one at a time
// (the log writer thread, during the flight); the scalar figures (maxima, saturation, count,
// first/last time) are kept as running values and the six signed error series (x y z in m,
// yaw pitch roll in deg), which the exact median and IQR need in full, are appended in binary
// to a scratch file (48 bytes a sample, on disk, not in memory). finish() reads the series
// back one axis at a time after the flight and calls axis_stats() on it: the same doubles in
// the same order as compute_tracking(RunLog), so the metrics are bit-identical. (Re-reading
// log.csv instead would be exact only to its %.6g digits.) Not real-time.
#include <cstdint>
#include <cstdio>
#include <string>

#include "app/telemetry/tracking_metrics.hpp"

namespace omav::telemetry {

class TrackingAccumulator {
 public:
  explicit TrackingAccumulator(int n_units) noexcept : n_units_(n_units) {}
  ~TrackingAccumulator();
  TrackingAccumulator(const TrackingAccumulator&) = delete;
  TrackingAccumulator& operator=(const TrackingAccumulator&) = delete;

  /// Opens the scratch file for the error series (unlinked at once: it lives while open).
  /// False, with the reason in error(), if it cannot be created.
  /// buf (optional): the stdio buffer to use, owned by the caller.
  bool open(const std::string& scratch_path, char* buf = nullptr, std::size_t buf_size = 0);
  /// One sample (in log order). A failed scratch write is counted and makes finish() throw.
  void add(const LogSample& s);
  /// Fills what compute_tracking fills. Throws std::runtime_error if the series is
  /// incomplete (scratch file not opened, a write or a read failed).
  void finish(RunMetrics& m);

  std::uint64_t samples() const noexcept { return n_; }
  std::uint64_t write_errors() const noexcept { return write_errors_; }
  const std::string& error() const noexcept { return error_; }

 private:
  int n_units_;
  std::FILE* f_{nullptr};
  std::string error_;
  std::uint64_t n_{0}, saturated_{0}, write_errors_{0};
  double power_sum_{0.0};
  double t_first_{0.0}, t_last_{0.0};
  double max_tilt_rate_{0.0}, max_tilt_rate_eq8_{0.0}, max_servo_rate_{0.0};
};

}  // namespace omav::telemetry
