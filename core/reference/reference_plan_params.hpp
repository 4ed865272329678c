#pragma once
// Numbers users tune for the references the flight modes generate (go-to, switch blend,
// takeoff, land). Plain data; the lead's config parser fills them. Suggested config keys
// (a `flight:` section of config/omav.yaml):
//   flight.reference.margin              (ReferencePlanParams::margin)
//   flight.reference.rate_margin         (ReferencePlanParams::rate_margin)
//   flight.reference.min_duration_s      (ReferencePlanParams::min_duration_s)
//   flight.reference.max_duration_s      (ReferencePlanParams::max_duration_s)
//   flight.takeoff.height_m              (TakeoffParams::height_m, `takeoff` without z)
//   flight.takeoff.climb_rate_m_s        (TakeoffParams::climb_rate_m_s)
//   flight.takeoff.accel_m_s2            (TakeoffParams::accel_m_s2)
//   flight.land.descent_rate_m_s         (LandParams::descent_rate_m_s)
//   flight.land.accel_m_s2               (LandParams::accel_m_s2)
namespace omav {

/// Duration search of a go-to or a blend (core/reference/reference_blend.hpp).
struct ReferencePlanParams {
  double margin{0.8};          // fraction of the NMPC's force and torque bounds (eq. 14) a plan
                               // may use, (0, 1]
  double rate_margin{0.8};     // ... of its force-rate and torque-rate bounds (eq. 15), (0, 1]:
                               // what the plan leaves of them is the feedback's (and what the
                               // servos' tilt rate allows: the NMPC's rate box is wider)
  double min_duration_s{0.2};  // shortest duration tried (> 0)
  double max_duration_s{20.0}; // longest; nothing feasible up to it: refused (≤ 2^16 · min)
};

/// Takeoff: vertical climb from the start pose (attitude held).
struct TakeoffParams {
  double height_m{1.0};        // climb above the start position when the command names none
  double climb_rate_m_s{0.5};  // peak vertical speed (> 0)
  double accel_m_s2{0.5};      // peak vertical acceleration (> 0)
};

/// Land: vertical descent from the current reference, continued below the start height
/// until the mode machine detects touchdown.
struct LandParams {
  double descent_rate_m_s{0.3};  // final vertical speed (> 0)
  double accel_m_s2{0.5};        // peak vertical acceleration reaching it (> 0)
};

}  // namespace omav
