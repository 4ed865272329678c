#pragma once
// The commands omav reads besides odometry and trajectories (docs/ros2-wire.md):
//   command/pose      geometry_msgs/PoseStamped -> PoseCommand (a go-to: p_W, q_WB)
//   command/operator  std_msgs/String           -> CommandText (one omav_ctl line, e.g.
//                     "takeoff 1.5"; parsed by the app's grammar, app/ops/command_text.hpp;
//                     the reply goes out on command/reply as the socket's reply text)
// noexcept and allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>

#include <geometry_msgs/msg/PoseStamped.h>
#include <std_msgs/msg/String.h>

#include "core/math/quaternion.hpp"
#include "drivers/dds/odometry_conversion.hpp"

namespace omav::dds {

struct PoseCommand {
  std::int64_t sender_stamp_ns{0};  // header.stamp, sender's clock
  Vec3 p_W_m{Vec3::Zero()};
  Quat q_WB{Quat::Identity()};      // normalised
};

/// The checks of odometry_to_sample on the pose (kNonFinite, kQuaternionNotUnit within
/// quat_norm_tolerance, kBadStamp); out untouched unless kNone.
OdometryError pose_command_from_msg(const geometry_msgs_msg_dds__PoseStamped_& msg,
                                    double quat_norm_tolerance, PoseCommand& out) noexcept;

inline constexpr std::size_t kCommandTextBytes = 256;  // longer lines are refused

struct CommandText {
  std::array<char, kCommandTextBytes> text{};  // NUL-terminated
};

enum class CommandTextError : std::uint8_t { kNone, kTooLong, kNull };
const char* to_string(CommandTextError e) noexcept;

/// Copies msg.data; kTooLong when it has kCommandTextBytes bytes or more (out untouched).
CommandTextError command_text_from_msg(const std_msgs_msg_dds__String_& msg, CommandText& out) noexcept;

}  // namespace omav::dds
