#pragma once
// nav_msgs/msg/Odometry <-> omav's state (core/model/rigid_body.hpp, hal/state_input.hpp).
//
// Frames (REP 105, and nav_msgs/Odometry's own comment): pose.pose is the pose of
// child_frame_id (the body, e.g. base_link) in header.frame_id (the world, e.g. odom/map);
// twist.twist is expressed in child_frame_id. omav's RigidBodyState keeps p_W, q_WB (body →
// world), v_B and w_B, so with TwistFrame::kChild (REP 105, the default)
//   p_W = position,  q_WB = (w, x, y, z) of orientation,  v_B = twist.linear,  w_B = twist.angular;
// with TwistFrame::kParent (a source that publishes its twist in the world frame, breaking
// REP 105) the twist is rotated into the body: v_B = R(q_WB)ᵀ linear, w_B = R(q_WB)ᵀ angular.
// ROS 2 quaternions are (x, y, z, w) Hamilton, the same rotation convention as Eigen's.
// The covariances are not read (omav's EKF has its own noise model).
// header.stamp is on the sender's clock: it is returned as sender_stamp_ns and m.stamp_ns is
// left 0 — the caller maps it to omav's time base (an offset estimate) and rejects stale and
// future samples. All functions: noexcept, allocation-free (they run on the DDS thread, not
// on a real-time thread, but need not allocate either).
#include <cstdint>

#include <nav_msgs/msg/Odometry.h>

#include "core/model/rigid_body.hpp"
#include "hal/state_input.hpp"

namespace omav::dds {

enum class TwistFrame : std::uint8_t { kChild, kParent };

enum class OdometryError : std::uint8_t {
  kNone,
  kNonFinite,          // a NaN or infinite position, orientation or twist component
  kQuaternionNotUnit,  // | |q| − 1 | > OdometryParams::quat_norm_tolerance (incl. q = 0)
  kBadStamp,           // header.stamp.nanosec ≥ 1e9
};
const char* to_string(OdometryError e) noexcept;

struct OdometryParams {
  TwistFrame twist_frame{TwistFrame::kChild};
  double quat_norm_tolerance{1e-3};  // as SampledTrajectory::kQuatNormTolerance; normalised within
};

struct OdometrySample {
  std::int64_t sender_stamp_ns{0};  // header.stamp, on the sender's clock
  hal::StateMeasurement m;          // valid = true, stamp_ns = 0 and seq = 0 for the caller to set
};

/// Converts msg into out (out untouched unless kNone is returned).
OdometryError odometry_to_sample(const nav_msgs_msg_dds__Odometry_& msg, const OdometryParams& params,
                                 OdometrySample& out) noexcept;

/// The Odometry of state x at stamp_ns (twist in the child frame, REP 105; covariances zero).
/// frame_id/child_frame_id are stored as pointers: they must outlive msg's use.
void odometry_from_state(const RigidBodyState& x, std::int64_t stamp_ns, char* frame_id,
                         char* child_frame_id, nav_msgs_msg_dds__Odometry_& msg) noexcept;

}  // namespace omav::dds
