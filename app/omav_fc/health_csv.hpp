#pragma once
// omav_fc's health.csv (app/omav_fc/main.cpp): streamed by the telemetry (main) thread, one row
// per status period. Non-real-time.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "app/omav_fc/report.hpp"

namespace omav::fc {

// health.csv, streamed by the telemetry (main) thread: one row per status period, flushed
// as written; the first failure is reported and the rest of the rows skipped (counted).
struct HealthCsv {
  std::FILE* f{nullptr};
  std::string path, error;
  std::uint64_t rows{0}, rows_not_written{0};
  void open(const std::string& p) {
    path = p;
    f = std::fopen(p.c_str(), "w");
    if (f == nullptr) error = std::strerror(errno);
    else write(fc::health_csv_header());
    rows = 0;
  }
  void write(const std::string& row) {
    if (f == nullptr || !error.empty()) {
      ++rows_not_written;
      return;
    }
    if (std::fprintf(f, "%s\n", row.c_str()) < 0 || std::fflush(f) != 0) {
      error = std::strerror(errno);
      ++rows_not_written;
      return;
    }
    ++rows;
  }
  bool close() {  // true if every row was written
    if (f != nullptr && std::fclose(f) != 0 && error.empty()) error = std::strerror(errno);
    f = nullptr;
    return error.empty();
  }
};

}  // namespace omav::fc
