#include "drivers/dds/input_messages.hpp"

#include <cmath>
#include <cstring>

#include "drivers/dds/ros2_time.hpp"

namespace omav::dds {

OdometryError pose_command_from_msg(const geometry_msgs_msg_dds__PoseStamped_& msg,
                                    double quat_norm_tolerance, PoseCommand& out) noexcept {
  std::int64_t t_ns = 0;
  if (!ros_time_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec, t_ns)) return OdometryError::kBadStamp;
  const auto& p = msg.pose.position;
  const auto& o = msg.pose.orientation;
  const Vec3 p_W(p.x, p.y, p.z);
  const Vec4 q_wxyz(o.w, o.x, o.y, o.z);
  if (!p_W.allFinite() || !q_wxyz.allFinite()) return OdometryError::kNonFinite;
  const double norm = q_wxyz.norm();
  if (!(std::abs(norm - 1.0) <= quat_norm_tolerance)) return OdometryError::kQuaternionNotUnit;
  out.sender_stamp_ns = t_ns;
  out.p_W_m = p_W;
  out.q_WB = from_wxyz(q_wxyz / norm);
  return OdometryError::kNone;
}

const char* to_string(CommandTextError e) noexcept {
  switch (e) {
    case CommandTextError::kNone: return "ok";
    case CommandTextError::kTooLong: return "command longer than 255 bytes";
    case CommandTextError::kNull: return "no text";
  }
  return "?";
}

CommandTextError command_text_from_msg(const std_msgs_msg_dds__String_& msg, CommandText& out) noexcept {
  if (msg.data == nullptr) return CommandTextError::kNull;
  const std::size_t len = std::strlen(msg.data);
  if (len >= kCommandTextBytes) return CommandTextError::kTooLong;
  std::memcpy(out.text.data(), msg.data, len + 1);
  return CommandTextError::kNone;
}

}  // namespace omav::dds
