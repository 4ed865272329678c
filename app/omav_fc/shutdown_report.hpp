#pragma once
// omav_fc's last stage (app/omav_fc/main.cpp): disarm, join every thread, write runtime.json,
// health.csv, log.csv and metrics.json (each write checked and reported).
#include "app/omav_fc/fc_flight.hpp"
#include "app/omav_fc/health_csv.hpp"

namespace omav::fc {

/// Returns the exit code: 0 flown, 1 never armed, 2 an output not written.
int report(const Options& o, Flight& f, const RunResult& r, HealthCsv& health);

}  // namespace omav::fc
