#pragma once
// The rows of log.csv (both binaries): the header and one row per LogSample. Plain stdio;
// the caller checks ferror(). Not real-time (formats).
#include <cstdio>

#include "app/flight/log_sample.hpp"

namespace omav::telemetry {

void write_log_csv_header(std::FILE* o, int n_units, int n_rotors);
void write_log_csv_row(std::FILE* o, const flight::LogSample& s, int n_units, int n_rotors);

}  // namespace omav::telemetry
