#pragma once
// Test-side builders of ROS 2 messages (the idlc C structs), owning the memory their
// sequences point into.
#include <cmath>
#include <cstddef>
#include <vector>

#include <nav_msgs/msg/Odometry.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include "core/math/quaternion.hpp"

namespace omav::test {

struct TrajPointSpec {
  double t_s{0.0};
  Vec3 p_W{Vec3::Zero()};
  Quat q{Quat::Identity()};        // written as given (not normalised)
  bool has_transform{true};
  bool has_velocity{false};
  Vec3 v_W{Vec3::Zero()};
  Vec3 w_W{Vec3::Zero()};          // angular velocity, world frame (mav_msgs)
  bool has_acceleration{false};
  Vec3 a_W{Vec3::Zero()};
  std::uint32_t nanosec_override{0};  // > 0: written as time_from_start.nanosec as is
};

/// A MultiDOFJointTrajectory_ over the specs; msg() stays valid while the builder lives.
class TrajectoryMsgBuilder {
 public:
  explicit TrajectoryMsgBuilder(const std::vector<TrajPointSpec>& specs)
      : tf_(specs.size()), vel_(specs.size()), acc_(specs.size()), pts_(specs.size()) {
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const TrajPointSpec& s = specs[i];
      auto& tf = tf_[i];
      tf.translation = {s.p_W.x(), s.p_W.y(), s.p_W.z()};
      tf.rotation = {s.q.x(), s.q.y(), s.q.z(), s.q.w()};
      auto& v = vel_[i];
      v.linear = {s.v_W.x(), s.v_W.y(), s.v_W.z()};
      v.angular = {s.w_W.x(), s.w_W.y(), s.w_W.z()};
      auto& a = acc_[i];
      a.linear = {s.a_W.x(), s.a_W.y(), s.a_W.z()};
      a.angular = {0.0, 0.0, 0.0};
      auto& p = pts_[i];
      p = trajectory_msgs_msg_dds__MultiDOFJointTrajectoryPoint_{};
      p.transforms = {1, s.has_transform ? 1u : 0u, &tf, false};
      p.velocities = {1, s.has_velocity ? 1u : 0u, &v, false};
      p.accelerations = {1, s.has_acceleration ? 1u : 0u, &a, false};
      const double sec = std::floor(s.t_s);
      p.time_from_start.sec = static_cast<std::int32_t>(sec);
      p.time_from_start.nanosec = s.nanosec_override > 0
                                      ? s.nanosec_override
                                      : static_cast<std::uint32_t>(std::llround((s.t_s - sec) * 1e9));
      if (p.time_from_start.nanosec >= 1000000000u && s.nanosec_override == 0) {
        p.time_from_start.sec += 1;
        p.time_from_start.nanosec -= 1000000000u;
      }
    }
    msg_ = trajectory_msgs_msg_dds__MultiDOFJointTrajectory_{};
    msg_.header.frame_id = frame_;
    joint_ = base_link_;
    msg_.joint_names = {1, 1, &joint_, false};
    msg_.points = {static_cast<std::uint32_t>(pts_.size()), static_cast<std::uint32_t>(pts_.size()),
                   pts_.data(), false};
  }
  trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& msg() { return msg_; }

 private:
  std::vector<geometry_msgs_msg_dds__Transform_> tf_;
  std::vector<geometry_msgs_msg_dds__Twist_> vel_, acc_;
  std::vector<trajectory_msgs_msg_dds__MultiDOFJointTrajectoryPoint_> pts_;
  char frame_[6] = "world";
  char base_link_[10] = "base_link";
  char* joint_{nullptr};
  trajectory_msgs_msg_dds__MultiDOFJointTrajectory_ msg_{};
};

/// n points along a smooth, slowly yawing line, 0.1 s apart, with velocity columns if asked.
inline std::vector<TrajPointSpec> line_specs(std::size_t n, bool with_velocity) {
  std::vector<TrajPointSpec> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i);
    v[i].t_s = t;
    v[i].p_W = Vec3(0.5 * t, -0.25 * t, 1.0 + 0.1 * t);
    v[i].q = Quat(Eigen::AngleAxisd(0.05 * static_cast<double>(i), Vec3::UnitZ()));
    v[i].has_velocity = with_velocity;
    v[i].v_W = Vec3(0.5, -0.25, 0.1);
    v[i].w_W = Vec3(0.5, 0.0, 0.0);
  }
  return v;
}

}  // namespace omav::test
