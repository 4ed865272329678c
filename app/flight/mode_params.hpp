#pragma once
// Numbers users tune for the flight modes (config/omav.yaml `flight:`, parsed by
// app/config/flight_config.cpp; behaviour in app/flight/mode_machine.hpp). Plain data.
#include "core/reference/reference_plan_params.hpp"
#include "core/reference/wrench_demand.hpp"

namespace omav::flight {

/// Pre-arm: what `arm` requires (docs/flight-modes.md).
struct PrearmParams {
  double window_s{1.0};          // the state stream is judged over this window
  double min_sample_rate_hz{50.0};  // fewer new samples per second in it: not healthy
  double max_speed_m_s{0.1};     // at rest: |v_W| below this ...
  double max_rate_rad_s{0.1};    // ... and |ω_B| below this
};

/// Touchdown in `land`: the vehicle stops descending while the reference goes on down.
struct TouchdownParams {
  double max_speed_m_s{0.1};     // |v_z| below this ...
  double min_lag_m{0.05};        // ... and the reference this far below the vehicle ...
  double time_s{0.5};            // ... for this long: touchdown, disarm
};

/// Degraded state stream while flying (docs/flight-modes.md, failsafe table): land.
struct DegradedParams {
  double window_s{1.0};               // judged over this window (at most 2 s)
  double max_withheld_fraction{0.3};  // more of the new samples withheld than this: degraded
};

struct ModeParams {
  ReferencePlanParams plan;      // go-to, blend, stop, takeoff, land duration search
  double failsafe_min_duration_s{2.0};  // a failsafe's stop / land blend lasts at least this
                                        // long (it may be flown by the PD: gentle), > 0
  TakeoffParams takeoff;
  LandParams land;
  double max_takeoff_height_m{10.0};  // `takeoff Z` beyond this is refused
  PrearmParams prearm;
  TouchdownParams touchdown;
  DegradedParams degraded;
  WrenchBounds bounds;           // the NMPC's bounds (eq. 14-15), unscaled: nmpc::reference_bounds
};

}  // namespace omav::flight
