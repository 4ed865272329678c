#pragma once
// The flight modes (issue 12; docs/flight-modes.md): what the vehicle is asked to do, above the
// supervisor (app/flight/failsafe.hpp) that decides what is safe to output. Run by the flight
// step's allocation half once per tick; plain code, no OS, no heap, no clock of its own.
//
//   disarmed --arm (pre-arm checks)--> armed (idle) --takeoff [Z]--> takeoff --top--> hold
//   takeoff | hold | goto | track --hold--> hold     --goto--> goto --target--> hold
//                                  --track FILE--> track --end, stopped--> hold
//                                  --land--> land --touchdown--> disarmed
//   armed --disarm--> disarmed;  any --kill--> disarmed (zero at once)
// A command the current mode does not take is refused with a reason, never ignored.
// References (app/flight/mode_reference.hpp) are planned inside the NMPC bounds × margin
// (core/reference/reference_blend.hpp) from the reference in use at the command's tick, so no
// switch makes the reference position, velocity or feed-forward wrench jump; a plan that
// cannot be made inside the bounds refuses the command (`infeasible`, with where and by how
// much). Failsafe reactions (the table in docs/flight-modes.md): the supervisor's NMPC and
// output causes stop into a hold at the reference pose, actuator errors and a degraded state
// stream land, a reference that is no longer finite holds the last finite pose; losing the
// state altogether is the supervisor's hover hold / disarm.
#include <cstdint>

#include "app/flight/failsafe.hpp"
#include "app/flight/mode_params.hpp"
#include "app/flight/mode_reference.hpp"
#include "app/flight/operator_command.hpp"
#include "app/flight/trajectory_slots.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::flight {

enum class Mode : std::uint8_t { kDisarmed = 0, kArmed, kTakeoff, kHold, kGoto, kTrack, kLand };
const char* to_string(Mode m) noexcept;

/// Why the mode machine changed the mode by itself (kNone: the operator did).
enum class ModeCause : std::uint8_t {
  kNone = 0,
  kTouchdown,          // land: touchdown detected, disarmed
  kNmpcFailsafe,       // supervisor failsafe nmpc_unhealthy: hold
  kOutputFailsafe,     // supervisor failsafe output_invalid: hold
  kActuatorFailsafe,   // supervisor failsafe actuator_error: land
  kStateDegraded,      // too many samples withheld while flying: land
  kReferenceInvalid,   // the reference evaluated to a non-finite / non-unit sample: hold
  kSupervisorDisarm,   // the supervisor disarmed (no state for the hold timeout, shutdown, ...)
  kKill,               // the operator's kill
  kPlanFailed,         // a failsafe's stop / land could not be planned inside the bounds: hold
};
const char* to_string(ModeCause c) noexcept;

/// Pre-arm checks (bit set; each failing one is named in the refusal).
enum PrearmCheck : std::uint32_t {
  kPrearmNoState = 1u << 0,            // no fresh, valid state sample
  kPrearmStateStream = 1u << 1,        // samples withheld / too few in the window: the observer
                                       // would not get a healthy stream
  kPrearmActuators = 1u << 2,          // the HAL does not take commands (write errors, silent ESCs)
  kPrearmReference = 1u << 3,          // the configured reference / trajectory is not finite
  kPrearmNotAtRest = 1u << 4,          // moving or rotating
  kPrearmSupervisor = 1u << 5,         // shutting down
};
/// Comma-separated names of the set bits ("no_state,not_at_rest"), into out (NUL-terminated).
void prearm_names(std::uint32_t bits, char* out, std::size_t size) noexcept;

/// What the mode machine sees each tick.
struct ModeInputs {
  double t_s{0.0};                     // flight time of this tick (0 on the ground)
  std::int64_t takeoff_ns{0};          // runtime time of flight time 0 (track_t0_ns → flight time)
  bool flying{false};
  FlightMode supervisor{FlightMode::kDisarmed};   // before this tick's supervisor step
  FailsafeReason reason{FailsafeReason::kNone};
  bool state_usable{false};            // the sample the controllers fly on is fresh and valid
  const RigidBodyState* x{nullptr};    // that sample (null: none yet)
  std::uint32_t prearm_failures{0};    // computed by the flight step this tick
  bool state_degraded{false};          // the degraded rule fires (flying)
};

class ModeMachine {
 public:
  ModeMachine(const ModeParams& p, const RigidBodyParams& model, const TrajectorySlots* slots) noexcept
      : p_(p), model_(model), slots_(slots) {}

  /// Before the supervisor's step: the operator's command (null: none) → its reply, and the
  /// supervisor command of this tick (touchdown and kill disarm through it).
  Command command(const OperatorCommand* op, const ModeInputs& in, CommandReply* reply) noexcept;
  /// The shell's legacy "fly the scenario" (omav_sim without a mission, omav_fc --arm auto):
  /// from armed, take off into `scenario` from flight time 0.
  Command fly_scenario(const Reference& scenario, const ModeInputs& in) noexcept;
  /// After the supervisor's step: follow its mode, react to a failsafe it entered, advance
  /// the mode (takeoff/goto/track end → hold).
  void update(const ModeInputs& in, FlightMode supervisor_after, FailsafeReason reason_after) noexcept;

  Mode mode() const noexcept { return mode_; }
  ModeCause cause() const noexcept { return cause_; }
  const ModeReference& reference() const noexcept { return ref_; }
  std::uint32_t mode_changes() const noexcept { return changes_; }
  std::uint64_t accepted() const noexcept { return accepted_; }
  std::uint64_t refused() const noexcept { return refused_; }
  /// Reference evaluations spent by the last plan (≤ 2 × kPlanMaxEvaluations: a track's blend
  /// and its stop).
  int last_plan_evaluations() const noexcept { return last_plan_evals_; }

 private:
  void set_mode(Mode m, ModeCause c) noexcept;
  bool flying_mode() const noexcept {
    return mode_ == Mode::kTakeoff || mode_ == Mode::kHold || mode_ == Mode::kGoto ||
           mode_ == Mode::kTrack || mode_ == Mode::kLand;
  }
  // Plans from the reference in use at t; false (reference unchanged) if infeasible. A
  // failsafe's plan lasts at least failsafe_min_duration_s (gentle: it may be flown by the PD).
  ReferencePlanParams plan_params(bool failsafe) const noexcept;
  bool plan_stop(double t_s, bool failsafe, ReferencePlan* plan) noexcept;
  bool plan_land(double t_s, bool failsafe, ReferencePlan* plan) noexcept;
  CommandRefusal handle(const OperatorCommand& op, const ModeInputs& in, Command* sup, char* detail,
                        std::size_t n) noexcept;
  bool touchdown(const ModeInputs& in) noexcept;
 public:
  /// land: ground contact suspected (the descent is held); touchdown follows after time_s.
  bool ground_contact() const noexcept { return contact_; }

 private:

  ModeParams p_;
  RigidBodyParams model_;
  const TrajectorySlots* slots_;
  Mode mode_{Mode::kDisarmed};
  ModeCause cause_{ModeCause::kNone};
  bool failsafe_landing_{false};   // land entered by a failsafe: only kill is accepted
  ModeReference ref_;
  ReferencePoint last_valid_{};    // the newest finite reference sample
  double touchdown_since_s_{-1.0};
  bool contact_{false};            // land: ground contact suspected, descent held
  std::uint32_t changes_{0};
  std::uint64_t accepted_{0};
  std::uint64_t refused_{0};
  int last_plan_evals_{0};
};

}  // namespace omav::flight
