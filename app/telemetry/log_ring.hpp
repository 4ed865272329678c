#pragma once
// The run log's real-time side: a fixed-size lock-free ring of LogSample rows, pushed by the
// allocation thread (single producer) and drained by the log writer (single consumer,
// app/telemetry/log_writer.hpp). Its length is fixed at start-up, independent of the flight's.
#include <cstddef>

#include "app/flight/log_sample.hpp"
#include "app/telemetry/spsc_ring.hpp"

namespace omav::telemetry {

using LogRing = SpscRing<flight::LogSample>;

/// Ring length in seconds of samples: 2 s (400 rows at 200 Hz, ~310 kB). The writer wakes
/// every 50 ms (kLogWriterWake, 10 rows), so the ring absorbs a writer held up by the disk or
/// the scheduler for ~2 s (40 wake-ups) before a sample is dropped.
constexpr double kLogRingSeconds = 2.0;
inline std::size_t log_ring_rows(double allocation_rate_hz) {
  return static_cast<std::size_t>(kLogRingSeconds * allocation_rate_hz + 0.5);
}

}  // namespace omav::telemetry
