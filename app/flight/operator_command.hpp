#pragma once
// An operator command as the flight step receives it (issue 12): the same words omav_ctl sends
// over the local socket and omav_sim --mission plays (docs/operator-protocol.md):
//   arm | disarm | takeoff [Z_M] | land | hold | goto X Y Z [YAW_RAD | QW QX QY QZ] |
//   track FILE | kill | status
// Plain fixed-size data (copied through lock-free queues into the allocation thread); parsing
// and the wire format live in app/ops, never in a real-time thread. `track FILE` reaches the
// flight step as a handle to a trajectory loaded and validated beforehand (outside the
// real-time threads); the file name is kept only for status and refusal messages.
#include <cstdint>
#include <limits>

#include "core/math/quaternion.hpp"

namespace omav::flight {

enum class OperatorVerb : std::uint8_t {
  kNone = 0,
  kArm,
  kDisarm,
  kTakeoff,
  kLand,
  kHold,
  kGoto,
  kTrack,
  kKill,
  kStatus,
};

struct OperatorCommand {
  OperatorVerb verb{OperatorVerb::kNone};
  std::uint32_t id{0};                 // echoed in the reply (0: none given)
  // takeoff [Z_M]: height above the start pose; NaN = the configured default.
  double takeoff_height_m{std::numeric_limits<double>::quiet_NaN()};
  // goto X Y Z [YAW | QW QX QY QZ] (world frame). Without an attitude: keep the current one.
  Vec3 goto_p_W_m{Vec3::Zero()};
  enum class GotoAttitude : std::uint8_t { kKeep = 0, kYaw, kQuaternion } goto_attitude{GotoAttitude::kKeep};
  double goto_yaw_rad{0.0};
  Quat goto_q_WB{Quat::Identity()};   // unit (checked by the parser)
  // track FILE: the file as given (for messages), and the slot of the pre-loaded trajectory.
  char track_file[192]{};
  std::int32_t track_slot{-1};
  // When the trajectory's t = 0 lies (runtime time, hal/time_base.hpp; a planner's stamp):
  // INT64_MIN = at the command's tick. In the past: joined where it is by then; in the future:
  // the blend brings the reference to its first pose, which it holds until then.
  std::int64_t track_t0_ns{std::numeric_limits<std::int64_t>::min()};
};

/// Why a command was refused (kNone: accepted). Stable names: to_string() is on the wire.
enum class CommandRefusal : std::uint8_t {
  kNone = 0,
  kInvalidInMode,     // the verb is not allowed in the current mode
  kPrearmFailed,      // arm: a pre-arm check failed (which one: prearm_failures bits)
  kBadArgument,       // non-finite, out of range, unknown trajectory slot, ...
  kBusy,              // a command is still being processed
  kInfeasible,        // goto / track: the reference would leave the NMPC bounds
};

struct CommandReply {
  std::uint32_t id{0};
  OperatorVerb verb{OperatorVerb::kNone};
  CommandRefusal refusal{CommandRefusal::kNone};
  std::uint32_t prearm_failures{0};    // bit set of PrearmCheck (arm refusals)
  char detail[160]{};                  // human-readable reason, NUL-terminated
  bool accepted() const noexcept { return refusal == CommandRefusal::kNone; }
};

}  // namespace omav::flight
