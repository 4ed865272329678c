#pragma once
// The messages omav publishes, each with the fixed storage its strings and sequences point
// into (sized once, at construction), filled from omav's plain data (docs/ros2-wire.md).
// fill()/set() are noexcept and allocation-free: the DDS thread fills from the snapshot the
// real-time threads left it, then Writer::write(&x.msg()).
//   PoseStampedMsg    reference          p_W, q_WB; frame_id = the world frame
//   WrenchStampedMsg  wrench             commanded f_B, τ_B; frame_id = the body frame
//                     disturbance        the EKF's Δf_W rotated into the body (Δf_B = R(q)ᵀ Δf_W,
//                                        eq. 17 keeps Δτ in the body already): one frame per message
//   JointStateMsg     actuators          "tilt_<i>" position = tilt angle [rad];
//                                        "rotor_<j>" velocity = rotor speed [rad/s]
//   PathMsg           predicted_path     the NMPC horizon's poses with their times
//   StatusMsg         status             DiagnosticStatus: level, message, key/value pairs
//   StringMsg         command/reply      a line of text
#include <array>
#include <cstddef>
#include <cstdint>

#include <diagnostic_msgs/msg/DiagnosticStatus.h>
#include <geometry_msgs/msg/PoseStamped.h>
#include <geometry_msgs/msg/WrenchStamped.h>
#include <nav_msgs/msg/Path.h>
#include <sensor_msgs/msg/JointState.h>
#include <std_msgs/msg/String.h>

#include "core/allocation/platform_geometry.hpp"
#include "core/model/rigid_body.hpp"
#include "hal/actuator_output.hpp"

namespace omav::dds {

inline constexpr std::size_t kFrameIdBytes = 32;

/// A frame id stored in place (truncated to kFrameIdBytes − 1 bytes).
struct FrameId {
  std::array<char, kFrameIdBytes> text{};
  explicit FrameId(const char* s) noexcept;
  char* c_str() noexcept { return text.data(); }
};

class PoseStampedMsg {
 public:
  explicit PoseStampedMsg(const char* frame_id = "world") noexcept;
  void fill(std::int64_t stamp_ns, const Vec3& p_W_m, const Quat& q_WB) noexcept;
  const geometry_msgs_msg_dds__PoseStamped_& msg() const noexcept { return msg_; }

 private:
  FrameId frame_;
  geometry_msgs_msg_dds__PoseStamped_ msg_{};
};

class WrenchStampedMsg {
 public:
  explicit WrenchStampedMsg(const char* frame_id = "base_link") noexcept;
  /// The commanded body wrench (f_B, τ_B).
  void fill(std::int64_t stamp_ns, const Wrench& w) noexcept;
  /// The estimated disturbance in the body frame: Δf_B = R(q_WB)ᵀ Δf_W, Δτ_B as is.
  void fill_disturbance(std::int64_t stamp_ns, const Disturbance& d, const Quat& q_WB) noexcept;
  const geometry_msgs_msg_dds__WrenchStamped_& msg() const noexcept { return msg_; }

 private:
  FrameId frame_;
  geometry_msgs_msg_dds__WrenchStamped_ msg_{};
};

class JointStateMsg {
 public:
  static constexpr std::size_t kMaxJoints = kMaxTiltUnits + kMaxRotors;
  JointStateMsg() noexcept;
  /// Joints tilt_0..tilt_{n_units−1} (position [rad]) then rotor_0..rotor_{n_rotors−1}
  /// (velocity [rad/s]); the other column of each is 0; effort is empty.
  void fill(const hal::ActuatorCommand& cmd) noexcept;
  const sensor_msgs_msg_dds__JointState_& msg() const noexcept { return msg_; }

 private:
  std::array<std::array<char, 12>, kMaxJoints> names_{};
  std::array<char*, kMaxJoints> name_ptrs_{};
  std::array<double, kMaxJoints> position_{}, velocity_{};
  FrameId frame_{""};
  sensor_msgs_msg_dds__JointState_ msg_{};
};

class PathMsg {
 public:
  static constexpr std::size_t kMaxPoses = 128;  // NMPC horizon_steps + 1 must fit
  explicit PathMsg(const char* frame_id = "world") noexcept;
  /// poses i = 0..n−1 at stamp_ns[i], from the states x[i]; false (message unchanged) when
  /// n > kMaxPoses.
  bool fill(const std::int64_t* stamp_ns, const RigidBodyState* x, std::size_t n) noexcept;
  const nav_msgs_msg_dds__Path_& msg() const noexcept { return msg_; }

 private:
  FrameId frame_;
  std::array<geometry_msgs_msg_dds__PoseStamped_, kMaxPoses> poses_{};
  nav_msgs_msg_dds__Path_ msg_{};
};

class StatusMsg {
 public:
  static constexpr std::size_t kMaxValues = 24;
  static constexpr std::size_t kKeyBytes = 32, kValueBytes = 96, kMessageBytes = 128;
  // diagnostic_msgs/DiagnosticStatus levels.
  static constexpr std::uint8_t kOk = 0, kWarn = 1, kError = 2, kStale = 3;
  StatusMsg(const char* name = "omav", const char* hardware_id = "omav_fc") noexcept;
  /// Starts a new status: level, message (truncated), no values.
  void reset(std::uint8_t level, const char* message) noexcept;
  /// Appends key = value (both truncated); false when kMaxValues are set already.
  bool add(const char* key, const char* value) noexcept;
  /// Appends key = the decimal value (snprintf into the fixed slot: no allocation).
  bool add(const char* key, double value) noexcept;
  bool add(const char* key, std::int64_t value) noexcept;
  const diagnostic_msgs_msg_dds__DiagnosticStatus_& msg() const noexcept { return msg_; }

 private:
  std::array<char, 64> name_{}, hw_{};
  std::array<char, kMessageBytes> message_{};
  std::array<std::array<char, kKeyBytes>, kMaxValues> keys_{};
  std::array<std::array<char, kValueBytes>, kMaxValues> values_{};
  std::array<diagnostic_msgs_msg_dds__KeyValue_, kMaxValues> kv_{};
  diagnostic_msgs_msg_dds__DiagnosticStatus_ msg_{};
};

class StringMsg {
 public:
  static constexpr std::size_t kBytes = 512;
  StringMsg() noexcept;
  /// The text (truncated to kBytes − 1 bytes; false when it was).
  bool set(const char* text) noexcept;
  const std_msgs_msg_dds__String_& msg() const noexcept { return msg_; }

 private:
  std::array<char, kBytes> text_{};
  std_msgs_msg_dds__String_ msg_{};
};

}  // namespace omav::dds
