#pragma once
// Fixed-capacity run log: one sample every allocation tick (5 ms). Capacity is reserved at
// start-up; push() is noexcept and allocation-free and says false when full (counted).
// Writing the CSV happens after the run, off the real-time path. omav_sim's log (lock-step,
// not real-time; its tests read samples()); omav_fc streams the same rows with fixed memory
// instead (app/telemetry/log_writer.hpp). Both format rows with app/telemetry/log_csv.hpp.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "app/flight/log_sample.hpp"

namespace omav::telemetry {

using LogSample = flight::LogSample;  // one row of log.csv (app/flight/log_sample.hpp)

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
