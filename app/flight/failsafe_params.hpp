#pragma once
// Failsafe thresholds (config/omav.yaml `runtime.failsafe`, parsed by
// app/config/runtime_config.cpp; behaviour in app/flight/failsafe.hpp). Plain data.
namespace omav::flight {

struct FailsafeParams {
  int stale_state_periods{3};      // state older than this many NMPC periods is stale
  int nmpc_bad_cycles{5};          // > this many consecutive NMPC overruns/failures → PD
  int actuator_error_cycles{10};   // >= this many consecutive write errors → failsafe
  int actuator_disarm_cycles{200}; // >= this many consecutive write errors → disarm
  double hold_timeout_s{1.0};      // failsafe with no usable state for this long → disarm
  int recovery_cycles{100};        // healthy allocation ticks that end a state/NMPC failsafe
                                   // (0 = latched until disarm)
};

}  // namespace omav::flight
