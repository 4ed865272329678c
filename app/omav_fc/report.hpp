#pragma once
// omav_fc's non-real-time reporting: the status line, the per-second health rows and the
// runtime.json summary (per-thread timing, heap/lock monitor, failsafe), all from one
// flight::FlightStatus snapshot (FlightRuntime::status()) plus the loops' health. Runs on the
// telemetry (main) thread only; it may allocate and format.
#include <string>

#include <nlohmann/json.hpp>

#include "app/omav_fc/flight_runtime.hpp"

namespace omav::fc {

/// One status line: mode, source and, per thread, cycles, overruns, latency and compute.
std::string status_line(const FlightRuntime& rt, const flight::FlightStatus& st, double t_s);
/// CSV header and row of the health log (one row per status period).
std::string health_csv_header();
std::string health_csv_row(const FlightRuntime& rt, const flight::FlightStatus& st, double t_s);
/// Everything the tests and tools/omav-jitter read.
nlohmann::json runtime_summary(const FlightRuntime& rt, const flight::FlightStatus& st, bool sim);

}  // namespace omav::fc
