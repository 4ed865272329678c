#pragma once
// Streams log.csv during the flight with fixed memory (issue 15): the allocation thread
// pushes one LogSample per tick into a fixed-size lock-free ring (LogRing, single producer);
// this writer's thread (non-real-time: SCHED_OTHER, not pinned, not monitored) wakes every
// kLogWriterWake, drains the ring into log.csv and into the tracking accumulator (whose
// error series go to a scratch file). Memory is the ring plus stdio buffers, whatever the
// flight's length. The real-time side never waits for the writer: a full ring refuses the
// sample (counted, LogRing::dropped()). I/O errors (disk full, unwritable --out) are counted
// and reported, never thrown into the flight: after the first failed write log.csv is left
// as it is (a gap would corrupt it) and further rows are counted as not written.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <pthread.h>

#include "app/telemetry/log_ring.hpp"
#include "app/telemetry/tracking_accumulator.hpp"

namespace omav::telemetry {

/// The writer's wake-up period: 50 ms (10 rows at 200 Hz per wake-up).
constexpr std::chrono::milliseconds kLogWriterWake{50};

struct LogWriterStats {
  std::uint64_t rows_written{0};      // complete rows in log.csv
  std::uint64_t rows_not_written{0};  // taken from the ring but lost to an I/O error
  std::uint64_t write_errors{0};      // failed open/write/flush/close of log.csv
  std::uint64_t metrics_errors{0};    // failed writes of the metrics' scratch series
  std::string error;                  // the first error, with the path
};

class LogWriter {
 public:
  LogWriter(LogRing& ring, int n_units, int n_rotors,
            std::chrono::milliseconds wake = kLogWriterWake) noexcept;
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Opens csv_path (header written) and the metrics scratch file, starts the thread.
  /// Failures are counted in stats(), not thrown: the flight goes on without a log.
  void start(const std::string& csv_path, const std::string& scratch_path);
  /// Drains what is left in the ring, closes log.csv (checked) and joins. Idempotent.
  void stop();
  /// Valid after stop().
  const LogWriterStats& stats() const noexcept { return stats_; }
  TrackingAccumulator& metrics() noexcept { return acc_; }
  /// The writer thread's scheduling policy (SCHED_OTHER expected), valid after start().
  int policy() const noexcept { return policy_.load(); }

 private:
  static void* entry(void* self) noexcept;
  void thread_main();
  void drain();
  void fail(const char* what);

  LogRing& ring_;
  int n_units_, n_rotors_;
  std::chrono::milliseconds wake_;
  TrackingAccumulator acc_;
  std::string path_;
  std::FILE* f_{nullptr};
  bool broken_{false};
  std::uint64_t flushed_rows_{0};  // rows_written at the last good flush
  LogWriterStats stats_;
  LogSample row_;
  std::atomic<bool> stop_{false};
  std::atomic<int> policy_{-1};
  pthread_t thread_{};
  bool running_{false}, stopped_{false};
  // stdio buffers owned here (allocated with the writer at start-up), so the writer thread
  // itself never calls malloc (no per-thread arena locked by mlockall).
  static constexpr std::size_t kCsvBuf = 64 * 1024, kSeriesBuf = 16 * 1024;
  char csv_buf_[kCsvBuf];
  char series_buf_[kSeriesBuf];
};

}  // namespace omav::telemetry
