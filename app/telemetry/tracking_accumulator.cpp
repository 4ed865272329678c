#include "app/telemetry/tracking_accumulator.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace omav::telemetry {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;  // as tracking_metrics.cpp
constexpr int kSeries = 7;                                     // x y z yaw pitch roll angle
}  // namespace

TrackingAccumulator::~TrackingAccumulator() {
  if (f_ != nullptr) std::fclose(f_);
}

bool TrackingAccumulator::open(const std::string& scratch_path, char* buf, std::size_t buf_size) {
  f_ = std::fopen(scratch_path.c_str(), "w+b");
  if (f_ == nullptr) {
    error_ = "cannot create " + scratch_path + ": " + std::strerror(errno);
    return false;
  }
  if (buf != nullptr) std::setvbuf(f_, buf, _IOFBF, buf_size);
  std::remove(scratch_path.c_str());  // no file left behind, whatever happens next
  return true;
}

void TrackingAccumulator::add(const LogSample& x) {
  double e[kSeries];
  for (int k = 0; k < 3; ++k) {
    e[k] = x.p_W_m(k) - x.p_ref_W_m(k);
    e[3 + k] = wrap_pi(x.euler_rad(k) - x.euler_ref_rad(k)) * kRadToDeg;
  }
  e[6] = attitude_error_angle_rad(x.q_ref_WB, x.q_WB) * kRadToDeg;
  if (f_ == nullptr || std::fwrite(e, sizeof(double), kSeries, f_) != kSeries) ++write_errors_;
  if (n_ == 0) t_first_ = x.t_s;
  t_last_ = x.t_s;
  ++n_;
  if (x.saturated) ++saturated_;
  power_sum_ += x.rotor_power_W;
  max_tilt_rate_ = std::max(max_tilt_rate_, x.tilt_cmd_rate_rad_s);
  for (int i = 0; i < n_units_; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    max_tilt_rate_eq8_ = std::max(max_tilt_rate_eq8_, std::abs(x.tilt_rate_eq8_rad_s[ii]));
    max_servo_rate_ = std::max(max_servo_rate_, std::abs(x.tilt_rate_rad_s[ii]));
  }
}

void TrackingAccumulator::finish(RunMetrics& m) {
  if (f_ == nullptr) throw std::runtime_error(error_.empty() ? "no error series" : error_);
  if (write_errors_ > 0 || std::fflush(f_) != 0)
    throw std::runtime_error("error series incomplete (" + std::to_string(write_errors_) + " writes failed)");
  std::vector<double> e(static_cast<std::size_t>(n_));
  double row[kSeries];
  for (int k = 0; k < kSeries; ++k) {  // one axis in memory at a time
    std::rewind(f_);
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (std::fread(row, sizeof(double), kSeries, f_) != kSeries)
        throw std::runtime_error("error series: short read at sample " + std::to_string(i));
      e[i] = row[k];
    }
    (k < 3 ? m.position[k] : k < 6 ? m.attitude[k - 3] : m.attitude_angle) = axis_stats(e);
  }
  m.max_tilt_rate_rad_s = std::max(m.max_tilt_rate_rad_s, max_tilt_rate_);
  m.max_tilt_rate_eq8_rad_s = std::max(m.max_tilt_rate_eq8_rad_s, max_tilt_rate_eq8_);
  m.max_servo_rate_rad_s = std::max(m.max_servo_rate_rad_s, max_servo_rate_);
  m.samples = n_;
  m.saturated_fraction = n_ == 0 ? 0.0 : static_cast<double>(saturated_) / static_cast<double>(n_);
  m.mean_rotor_power_W = n_ == 0 ? 0.0 : power_sum_ / static_cast<double>(n_);
  m.duration_s = n_ == 0 ? 0.0 : t_last_ - t_first_;
}

}  // namespace omav::telemetry
