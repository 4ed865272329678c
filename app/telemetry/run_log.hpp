#pragma once
// Fixed-capacity run log: one sample every allocation tick (5 ms). Capacity is reserved at
// start-up; push() is noexcept and allocation-free and says false when full (counted).
// Writing the CSV happens after the run, off the real-time path.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/allocation/platform_geometry.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::telemetry {

struct LogSample {
  double t_s{0.0};
  Vec3 p_ref_W_m, euler_ref_rad;      // reference position, ZYX Euler [yaw pitch roll]
  Vec3 p_W_m, euler_rad;              // true state
  Vec3 v_ref_W_m_s, v_W_m_s;
  Vec3 w_ref_B_rad_s, w_B_rad_s;
  Vec6 wrench_cmd{Vec6::Zero()};      // [f_B τ_B] commanded to the allocation
  Vec6 wrench_rate_cmd{Vec6::Zero()}; // its rate (NMPC input u)
  Vec6 disturbance_hat{Vec6::Zero()}; // [Δf̂_W Δτ̂_B]
  Vec6 disturbance_true{Vec6::Zero()};
  std::array<double, kMaxRotors> rotor_speed_rad_s{};     // commanded
  std::array<double, kMaxTiltUnits> tilt_cmd_rad{};
  std::array<double, kMaxTiltUnits> tilt_rad{};           // actual servo angle
  std::array<double, kMaxTiltUnits> tilt_rate_eq8_rad_s{};
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s{};    // actual servo rate
  double tilt_cmd_rate_rad_s{0.0};    // max over units of |Δα_cmd| / period
  bool saturated{false};
  std::uint8_t controller_status{0};
};

class RunLog {
 public:
  /// Start-up: reserve room for `capacity` samples.
  explicit RunLog(std::size_t capacity) { samples_.reserve(capacity); }
  bool push(const LogSample& s) noexcept {
    if (samples_.size() == samples_.capacity()) {
      ++dropped_;
      return false;
    }
    samples_.push_back(s);
    return true;
  }
  const std::vector<LogSample>& samples() const noexcept { return samples_; }
  std::uint64_t dropped() const noexcept { return dropped_; }
  /// Writes the CSV (header + one row per sample). Throws std::runtime_error on I/O failure.
  void write_csv(const std::string& path, int n_units, int n_rotors) const;

 private:
  std::vector<LogSample> samples_;
  std::uint64_t dropped_{0};
};

}  // namespace omav::telemetry
