// The streaming log writer (omav_fc): the log.csv it streams is byte-identical to
// RunLog::write_csv of the same samples (omav_sim's in-memory path), the metrics from its
// accumulator are bit-identical to compute_tracking over the samples in memory, and I/O
// errors (disk full, a missing directory) are counted and reported without ever making
// the producer wait.
#include "app/telemetry/log_writer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "app/telemetry/run_log.hpp"

namespace omav::telemetry {
namespace {

namespace fs = std::filesystem;
constexpr int kUnits = 6, kRotors = 12;

// A flight-like series: errors of both signs, yaw crossing ±π, some saturated ticks.
LogSample sample(int i) {
  LogSample s;
  const double t = i * 0.005;
  s.t_s = t;
  s.p_ref_W_m = Vec3(std::sin(t), std::sin(2 * t), 1.0);
  s.p_W_m = s.p_ref_W_m + Vec3(0.01 * std::sin(7 * t), -0.003 * std::cos(3 * t), 0.002 * std::sin(11 * t + 1));
  s.euler_ref_rad = Vec3(3.14159 * std::sin(0.3 * t), 0.1, -0.05);
  s.euler_rad = s.euler_ref_rad + Vec3(0.02 * std::sin(5 * t), 0.001 * (i % 7), -0.004);
  s.saturated = i % 13 == 0;
  s.tilt_cmd_rate_rad_s = std::abs(std::sin(0.1 * i));
  for (int u = 0; u < kUnits; ++u) {
    s.tilt_rate_eq8_rad_s[static_cast<std::size_t>(u)] = std::sin(0.01 * i + u);
    s.tilt_rate_rad_s[static_cast<std::size_t>(u)] = -std::cos(0.02 * i + u);
    s.tilt_cmd_rad[static_cast<std::size_t>(u)] = 0.1 * u;
  }
  for (int k = 0; k < kRotors; ++k) s.rotor_speed_rad_s[static_cast<std::size_t>(k)] = 500.0 + k + i * 1e-3;
  s.controller_status = static_cast<std::uint8_t>(i % 3);
  return s;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("omav_log_writer_test_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expect_same(const AxisStats& a, const AxisStats& b) {
  EXPECT_EQ(a.median_abs, b.median_abs);
  EXPECT_EQ(a.iqr, b.iqr);
  EXPECT_EQ(a.rmse, b.rmse);
  EXPECT_EQ(a.max_abs, b.max_abs);
}

// 2500 rows (12.5 s at 200 Hz) through a 64-row ring (many wrap-arounds) to a 5 ms writer
// (the producer waits when the ring is full: this test is about the bytes, not drops): both
// outputs as from the samples in memory.
TEST(LogWriter, StreamsTheSameCsvBytesAndTheSameMetricsAsTheInMemoryLog) {
  const fs::path d = fresh("same");
  constexpr int kN = 2500;
  RunLog mem(kN);
  LogRing ring(64);
  LogWriter w(ring, kUnits, kRotors, std::chrono::milliseconds(5));
  w.start((d / "log.csv").string(), (d / ".scratch").string());
  for (int i = 0; i < kN; ++i) {
    const LogSample s = sample(i);
    mem.push(s);
    while (!ring.push(s)) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a loaded host
    if (i % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  w.stop();
  EXPECT_EQ(w.stats().rows_written, static_cast<std::uint64_t>(kN));
  EXPECT_EQ(w.stats().write_errors, 0u);
  EXPECT_EQ(w.stats().metrics_errors, 0u);
  EXPECT_TRUE(w.stats().error.empty()) << w.stats().error;
  EXPECT_FALSE(fs::exists(d / ".scratch")) << "the scratch file is unlinked";

  mem.write_csv((d / "mem.csv").string(), kUnits, kRotors);
  const std::string streamed = slurp(d / "log.csv"), in_memory = slurp(d / "mem.csv");
  EXPECT_GT(in_memory.size(), 1000000u);
  EXPECT_TRUE(streamed == in_memory) << "log.csv differs from RunLog::write_csv";

  RunMetrics a, b;
  compute_tracking(mem, kUnits, a);
  w.metrics().finish(b);
  for (int k = 0; k < 3; ++k) {
    expect_same(a.position[k], b.position[k]);
    expect_same(a.attitude[k], b.attitude[k]);
  }
  EXPECT_GT(a.attitude[0].max_abs, 0.5);  // the series is not trivial
  EXPECT_EQ(a.max_tilt_rate_rad_s, b.max_tilt_rate_rad_s);
  EXPECT_EQ(a.max_tilt_rate_eq8_rad_s, b.max_tilt_rate_eq8_rad_s);
  EXPECT_EQ(a.max_servo_rate_rad_s, b.max_servo_rate_rad_s);
  EXPECT_EQ(a.saturated_fraction, b.saturated_fraction);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(b.samples, static_cast<std::uint64_t>(kN));
}

// Disk full (/dev/full takes the open, refuses every write): the errors are counted, every
// row is accounted for as not written, and the producer is never held up.
TEST(LogWriter, DiskFullIsCountedAndNeverBlocksTheProducer) {
  LogRing ring(400);
  LogWriter w(ring, kUnits, kRotors, std::chrono::milliseconds(5));
  const fs::path d = fresh("full");
  w.start("/dev/full", (d / ".scratch").string());
  double worst_push_s = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const LogSample s = sample(i);
    const auto t0 = std::chrono::steady_clock::now();
    ring.push(s);
    worst_push_s = std::max(worst_push_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (i % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  w.stop();
  EXPECT_GE(w.stats().write_errors, 1u);
  EXPECT_NE(w.stats().error.find("/dev/full"), std::string::npos) << w.stats().error;
  EXPECT_EQ(w.stats().rows_written + w.stats().rows_not_written + ring.dropped(), 2000u);
  EXPECT_GT(w.stats().rows_not_written, 0u);
  EXPECT_LT(worst_push_s, 0.01);
  RunMetrics m;  // the metrics' series lives elsewhere and is complete
  w.metrics().finish(m);
  EXPECT_EQ(m.samples + ring.dropped(), 2000u);
}

TEST(LogWriter, AnUncreatableFileIsReportedWithItsPathAndTheFlightGoesOn) {
  LogRing ring(8);
  LogWriter w(ring, kUnits, kRotors, std::chrono::milliseconds(5));
  w.start("/nonexistent_dir_omav/log.csv", "/nonexistent_dir_omav/.scratch");
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(ring.push(sample(i)));
  w.stop();
  EXPECT_EQ(w.stats().write_errors, 1u);
  EXPECT_EQ(w.stats().rows_not_written, 5u);
  EXPECT_NE(w.stats().error.find("/nonexistent_dir_omav/log.csv"), std::string::npos) << w.stats().error;
  RunMetrics m;
  EXPECT_THROW(w.metrics().finish(m), std::runtime_error);
}

}  // namespace
}  // namespace omav::telemetry
