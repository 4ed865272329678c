#include "drivers/dds/trajectory_conversion.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/dds/ros2_time.hpp"

namespace omav::dds {

const char* to_string(TrajectoryMsgError e) noexcept {
  switch (e) {
    case TrajectoryMsgError::kNone: return "ok";
    case TrajectoryMsgError::kTooFewPoints: return to_string(SampleError::kTooFewPoints);
    case TrajectoryMsgError::kTooManyPoints: return to_string(SampleError::kTooManyPoints);
    case TrajectoryMsgError::kNonFinite: return to_string(SampleError::kNonFinite);
    case TrajectoryMsgError::kTimeNotIncreasing: return to_string(SampleError::kTimeNotIncreasing);
    case TrajectoryMsgError::kQuaternionNotUnit: return to_string(SampleError::kQuaternionNotUnit);
    case TrajectoryMsgError::kRotationStepTooLarge: return to_string(SampleError::kRotationStepTooLarge);
    case TrajectoryMsgError::kNoTransform: return "no transform (transforms[] is empty)";
    case TrajectoryMsgError::kColumnsInconsistent: return "velocities or accelerations given for some points only";
    case TrajectoryMsgError::kBadTime: return "time field with nanosec >= 1e9";
  }
  return "?";
}

namespace {

using Msg = trajectory_msgs_msg_dds__MultiDOFJointTrajectory_;
using Point = trajectory_msgs_msg_dds__MultiDOFJointTrajectoryPoint_;

Vec3 vec(const geometry_msgs_msg_dds__Vector3_& v) noexcept { return Vec3(v.x, v.y, v.z); }

TrajectoryConversion fail(TrajectoryConversion c, TrajectoryMsgError e, std::size_t i) noexcept {
  c.error = e;
  c.index = i;
  c.n = 0;
  return c;
}

}  // namespace

TrajectoryConversion trajectory_from_msg(const Msg& msg, TrajectorySample* out,
                                         std::size_t capacity) noexcept {
  TrajectoryConversion c;
  const std::size_t n = msg.points._length;
  if (!ros_time_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec, c.header_stamp_ns))
    return fail(c, TrajectoryMsgError::kBadTime, 0);
  if (n < SampledTrajectory::kMinPoints) return fail(c, TrajectoryMsgError::kTooFewPoints, n);
  if (n > std::min(capacity, SampledTrajectory::kCapacity))
    return fail(c, TrajectoryMsgError::kTooManyPoints, n);

  const Point* pts = msg.points._buffer;
  std::size_t with_v = 0, with_a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (pts[i].velocities._length > 0) ++with_v;
    if (pts[i].accelerations._length > 0) ++with_a;
  }
  for (std::size_t i = 0; i < n; ++i) {  // the first point whose column differs from point 0
    const bool v = pts[i].velocities._length > 0, a = pts[i].accelerations._length > 0;
    if ((with_v != 0 && with_v != n && v != (pts[0].velocities._length > 0)) ||
        (with_a != 0 && with_a != n && a != (pts[0].accelerations._length > 0)))
      return fail(c, TrajectoryMsgError::kColumnsInconsistent, i);
  }
  c.columns.velocity = with_v == n;
  c.columns.body_rate = with_v == n;
  c.columns.acceleration = with_a == n;

  for (std::size_t i = 0; i < n; ++i) {
    const Point& pt = pts[i];
    if (pt.transforms._length == 0) return fail(c, TrajectoryMsgError::kNoTransform, i);
    std::int64_t t_ns = 0;
    if (!ros_time_to_ns(pt.time_from_start.sec, pt.time_from_start.nanosec, t_ns))
      return fail(c, TrajectoryMsgError::kBadTime, i);
    const auto& tf = pt.transforms._buffer[0];
    const Vec3 p_W = vec(tf.translation);
    const Vec4 q_wxyz(tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z);
    if (!p_W.allFinite() || !q_wxyz.allFinite()) return fail(c, TrajectoryMsgError::kNonFinite, i);
    const double norm = q_wxyz.norm();
    if (!(std::abs(norm - 1.0) <= SampledTrajectory::kQuatNormTolerance))
      return fail(c, TrajectoryMsgError::kQuaternionNotUnit, i);

    TrajectorySample s;
    s.t_s = static_cast<double>(t_ns) * 1e-9;
    s.p_W_m = p_W;
    s.q_WB = from_wxyz(q_wxyz / norm);
    if (c.columns.velocity) {
      const Vec3 v_W = vec(pt.velocities._buffer[0].linear);
      const Vec3 w_W = vec(pt.velocities._buffer[0].angular);
      if (!v_W.allFinite() || !w_W.allFinite()) return fail(c, TrajectoryMsgError::kNonFinite, i);
      s.v_W_m_s = v_W;
      s.w_B_rad_s = s.q_WB.conjugate() * w_W;  // w_B = R(q)ᵀ w_W
    }
    if (c.columns.acceleration) {
      const Vec3 a_W = vec(pt.accelerations._buffer[0].linear);
      if (!a_W.allFinite()) return fail(c, TrajectoryMsgError::kNonFinite, i);
      s.a_W_m_s2 = a_W;
    }
    if (i > 0) {
      if (!(s.t_s > out[i - 1].t_s)) return fail(c, TrajectoryMsgError::kTimeNotIncreasing, i);
      const double dot = std::min(1.0, std::abs(out[i - 1].q_WB.dot(s.q_WB)));
      if (2.0 * std::acos(dot) > SampledTrajectory::kMaxRotationStep_rad)
        return fail(c, TrajectoryMsgError::kRotationStepTooLarge, i);
    }
    out[i] = s;
  }
  c.n = n;
  return c;
}

std::string describe(const TrajectoryConversion& c, const std::string& topic) {
  if (c.ok()) return topic + ": " + std::to_string(c.n) + " points: ok";
  if (c.error == TrajectoryMsgError::kTooFewPoints || c.error == TrajectoryMsgError::kTooManyPoints)
    return topic + ": " + std::to_string(c.index) + " points: " + to_string(c.error) + " (expected " +
           std::to_string(SampledTrajectory::kMinPoints) + ".." +
           std::to_string(SampledTrajectory::kCapacity) + ")";
  return topic + ": point " + std::to_string(c.index) + ": " + to_string(c.error);
}

}  // namespace omav::dds
