#pragma once
// Rotor speed <-> DroneCAN esc.RawCommand value (config `can:`), before the direction sign:
//   map(ω) = 0 for ω ≤ 0 (or NaN), else round(raw_min + (raw_max − raw_min)·clamp((ω − ω_min)/(ω_max − ω_min)))
//   inverse(raw) = 0 for raw = 0, else ω_min + (raw − raw_min)·(ω_max − ω_min)/(raw_max − raw_min)
// The one copy of the map: CanActuatorOutput (the vehicle side) and can_plant_emulator (the
// simulated ESCs) both use it. Pure, noexcept, no heap.
#include "drivers/can_hal/can_actuator_params.hpp"

namespace omav::drivers::can_hal {

/// The raw command for a rotor speed [rad/s] (before the direction sign).
int raw_for_speed(const CanActuatorParams& p, double w_rad_s) noexcept;
/// Inverse of raw_for_speed on (raw_min, raw_max] (0 for raw = 0): the speed an ESC runs at.
double speed_for_raw(const CanActuatorParams& p, int raw) noexcept;

}  // namespace omav::drivers::can_hal
