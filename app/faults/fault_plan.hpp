#pragma once
// The one fault vocabulary of omav_sim and omav_fc (`--fault KIND@T[:MAGNITUDE]`, T in
// flight time, s since take-off). Faults exercise the failsafe and the observer's gate;
// both binaries inject them at the same places (app/faults/*), so a fault means the same
// in the lock-step simulation and on the real-time runtime.
//   state-stale@T            the state input goes silent (no new samples from T on)
//   state-nan@T[:N]          the next N samples (default: every one from T on) carry NaN position
//   state-jump@T[:M]         2 samples off by M metres in x_W (default 10): a mocap glitch
//   state-attitude@T[:DEG]   2 samples rotated by DEG about x_B (default 90)
//   state-future@T[:S]       the sample at T is stamped S s in the future (default 3600),
//                            then the input goes silent: a sender's clock jump or a forgery
//   state-past@T[:S]         the same with a stamp S s in the past (default 3600)
//   cpu-freeze@T[:MS]        the flight step is not run for MS ms (default 100) while the
//                            world goes on: a frozen CPU (omav_fc: the sim/alloc CPU is held)
//   actuator-error@T         the actuator output reports bus errors from T on
//   nmpc-fail@T              the wrench controller reports failure from T on
//   odometry-vanish@T        omav_fc --hal sim --state dds only: the simulated mocap's DDS
//                            publisher is deleted at T (a ROS node that dies mid-flight)
// The old omav_sim spellings nan@T, jump@T:M and attitude@T:DEG are refused with a message
// naming the new one.
#include <string>

namespace omav::faults {

struct FaultPlan {
  double state_stale_at_s{-1.0};   // < 0: never
  double state_nan_at_s{-1.0};
  int state_nan_samples{0};        // 0: every sample from then on
  double state_jump_at_s{-1.0};
  double state_jump_m{10.0};
  double state_attitude_at_s{-1.0};
  double state_attitude_deg{90.0};
  double state_future_at_s{-1.0};
  double state_future_s{3600.0};
  double state_past_at_s{-1.0};
  double state_past_s{3600.0};
  double cpu_freeze_at_s{-1.0};
  double cpu_freeze_ms{100.0};
  double actuator_error_at_s{-1.0};
  double nmpc_fail_at_s{-1.0};
  double odometry_vanish_at_s{-1.0};

  /// Number of faults set.
  int count() const noexcept;
};

/// Adds one --fault spec to plan. Throws std::invalid_argument with a message that names the
/// spec and what was expected (or the new spelling of an old one, or a kind given twice).
void add_fault(const std::string& spec, FaultPlan& plan);

/// The --fault help text.
const char* fault_help() noexcept;

}  // namespace omav::faults
