#include "drivers/dds/odometry_conversion.hpp"

#include <cmath>

#include "drivers/dds/ros2_time.hpp"

namespace omav::dds {

const char* to_string(OdometryError e) noexcept {
  switch (e) {
    case OdometryError::kNone: return "ok";
    case OdometryError::kNonFinite: return "non-finite value";
    case OdometryError::kQuaternionNotUnit: return "quaternion not unit";
    case OdometryError::kBadStamp: return "header.stamp.nanosec >= 1e9";
  }
  return "?";
}

namespace {

Vec3 vec(const geometry_msgs_msg_dds__Vector3_& v) noexcept { return Vec3(v.x, v.y, v.z); }

void put(const Vec3& v, geometry_msgs_msg_dds__Vector3_& out) noexcept {
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
}

}  // namespace

OdometryError odometry_to_sample(const nav_msgs_msg_dds__Odometry_& msg, const OdometryParams& params,
                                 OdometrySample& out) noexcept {
  std::int64_t stamp_ns = 0;
  if (!ros_time_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec, stamp_ns))
    return OdometryError::kBadStamp;
  const auto& pos = msg.pose.pose.position;
  const auto& o = msg.pose.pose.orientation;
  const Vec3 p_W(pos.x, pos.y, pos.z);
  const Vec4 q_wxyz(o.w, o.x, o.y, o.z);
  const Vec3 lin = vec(msg.twist.twist.linear);
  const Vec3 ang = vec(msg.twist.twist.angular);
  if (!p_W.allFinite() || !q_wxyz.allFinite() || !lin.allFinite() || !ang.allFinite())
    return OdometryError::kNonFinite;
  const double norm = q_wxyz.norm();
  if (!(std::abs(norm - 1.0) <= params.quat_norm_tolerance)) return OdometryError::kQuaternionNotUnit;
  const Quat q_WB = from_wxyz(q_wxyz / norm);

  out.sender_stamp_ns = stamp_ns;
  out.m = hal::StateMeasurement{};
  out.m.valid = true;
  out.m.x.p_W_m = p_W;
  out.m.x.q_WB = q_WB;
  if (params.twist_frame == TwistFrame::kChild) {  // REP 105: already the body frame
    out.m.x.v_B_m_s = lin;
    out.m.x.w_B_rad_s = ang;
  } else {  // world-frame twist: v_B = R(q)ᵀ v_W, w_B = R(q)ᵀ w_W
    out.m.x.v_B_m_s = q_WB.conjugate() * lin;
    out.m.x.w_B_rad_s = q_WB.conjugate() * ang;
  }
  return OdometryError::kNone;
}

void odometry_from_state(const RigidBodyState& x, std::int64_t stamp_ns, char* frame_id,
                         char* child_frame_id, nav_msgs_msg_dds__Odometry_& msg) noexcept {
  msg = nav_msgs_msg_dds__Odometry_{};
  ns_to_ros_time(stamp_ns, msg.header.stamp.sec, msg.header.stamp.nanosec);
  msg.header.frame_id = frame_id;
  msg.child_frame_id = child_frame_id;
  msg.pose.pose.position.x = x.p_W_m.x();
  msg.pose.pose.position.y = x.p_W_m.y();
  msg.pose.pose.position.z = x.p_W_m.z();
  msg.pose.pose.orientation.w = x.q_WB.w();
  msg.pose.pose.orientation.x = x.q_WB.x();
  msg.pose.pose.orientation.y = x.q_WB.y();
  msg.pose.pose.orientation.z = x.q_WB.z();
  put(x.v_B_m_s, msg.twist.twist.linear);
  put(x.w_B_rad_s, msg.twist.twist.angular);
}

}  // namespace omav::dds
