#pragma once
// trajectory_msgs/msg/MultiDOFJointTrajectory -> the points of a SampledTrajectory
// (core/reference/sampled_trajectory.hpp), as mav_control_rw / mav_msgs read it (only the
// first joint; docs/ros2-wire.md):
//   t_s        = points[i].time_from_start                       (s after header.stamp)
//   p_W_m      = points[i].transforms[0].translation             (world)
//   q_WB       = points[i].transforms[0].rotation                (body → world, normalised)
//   v_W_m_s    = points[i].velocities[0].linear                  (world)
//   w_B_rad_s  = R(q_WB)ᵀ · points[i].velocities[0].angular      (mav_msgs: angular velocity in
//                the world frame; omav's samples hold it in the body frame)
//   a_W_m_s2   = points[i].accelerations[0].linear               (world; .angular is not read)
// A column (velocities, accelerations) is given when every point has one, absent when none
// has: mixed is an error. Further joints (transforms[1..]) are ignored, as mav_msgs does.
// header.stamp (sender's clock, 0 = "now" by ROS convention) is returned for the caller to
// map to omav time (OperatorCommand::track_t0_ns).
// The checks are SampledTrajectory::assign()'s (the same error names, the first bad point),
// plus what only a message can get wrong (no transform, mixed columns, a bad time field), so a
// trajectory that converts assigns. trajectory_from_msg is noexcept and allocation-free;
// describe() allocates (it runs where the refusal is reported).
#include <cstddef>
#include <cstdint>
#include <string>

#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include "core/reference/sampled_trajectory.hpp"

namespace omav::dds {

enum class TrajectoryMsgError : std::uint8_t {
  kNone,
  kTooFewPoints,          // n < SampledTrajectory::kMinPoints
  kTooManyPoints,         // n > SampledTrajectory::kCapacity (or the caller's buffer)
  kNonFinite,             // a NaN or infinite translation, rotation, velocity or acceleration
  kTimeNotIncreasing,     // time_from_start[i] ≤ time_from_start[i−1]
  kQuaternionNotUnit,     // | |q| − 1 | > SampledTrajectory::kQuatNormTolerance
  kRotationStepTooLarge,  // more than SampledTrajectory::kMaxRotationStep_rad between i−1 and i
  kNoTransform,           // points[i].transforms is empty
  kColumnsInconsistent,   // velocities (or accelerations) given for some points but not all
  kBadTime,               // a Time/Duration with nanosec ≥ 1e9
};
const char* to_string(TrajectoryMsgError e) noexcept;

struct TrajectoryConversion {
  TrajectoryMsgError error{TrajectoryMsgError::kNone};
  std::size_t index{0};              // the offending point (kTooFewPoints/kTooManyPoints: n)
  std::size_t n{0};                  // points written to out (0 on failure)
  SampleColumns columns;             // which optional columns the message gave
  std::int64_t header_stamp_ns{0};   // header.stamp, sender's clock
  bool ok() const noexcept { return error == TrajectoryMsgError::kNone; }
};

/// Fills out[0..n) from msg; capacity is out's size (at most SampledTrajectory::kCapacity
/// points are ever accepted). noexcept, allocation-free, O(n).
TrajectoryConversion trajectory_from_msg(const trajectory_msgs_msg_dds__MultiDOFJointTrajectory_& msg,
                                         TrajectorySample* out, std::size_t capacity) noexcept;

/// "TOPIC: point I: reason" (TOPIC: the DDS topic name, e.g. rt/omav/command/trajectory;
/// for the point count "TOPIC: N points: reason (expected K..M)"), like app/trajectory's
/// "FILE:LINE: reason".
std::string describe(const TrajectoryConversion& c, const std::string& topic);

}  // namespace omav::dds
