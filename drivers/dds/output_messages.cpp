#include "drivers/dds/output_messages.hpp"

#include <cstdio>
#include <cstring>

#include "drivers/dds/ros2_time.hpp"

namespace omav::dds {

namespace {

// Copies s into dst (NUL-terminated, truncated); false when truncated.
template <std::size_t N>
bool copy_text(std::array<char, N>& dst, const char* s) noexcept {
  const std::size_t len = std::strlen(s);
  const std::size_t n = len < N ? len : N - 1;
  std::memcpy(dst.data(), s, n);
  dst[n] = '\0';
  return n == len;
}

void put(const Vec3& v, geometry_msgs_msg_dds__Vector3_& out) noexcept { out = {v.x(), v.y(), v.z()}; }

void put_pose(const Vec3& p, const Quat& q, geometry_msgs_msg_dds__Pose_& out) noexcept {
  out.position = {p.x(), p.y(), p.z()};
  out.orientation = {q.x(), q.y(), q.z(), q.w()};
}

void stamp(std::int64_t t_ns, builtin_interfaces_msg_dds__Time_& out) noexcept {
  ns_to_ros_time(t_ns, out.sec, out.nanosec);
}

}  // namespace

FrameId::FrameId(const char* s) noexcept { copy_text(text, s); }

PoseStampedMsg::PoseStampedMsg(const char* frame_id) noexcept : frame_(frame_id) {
  msg_.header.frame_id = frame_.c_str();
  msg_.pose.orientation.w = 1.0;
}

void PoseStampedMsg::fill(std::int64_t stamp_ns, const Vec3& p_W_m, const Quat& q_WB) noexcept {
  stamp(stamp_ns, msg_.header.stamp);
  put_pose(p_W_m, q_WB, msg_.pose);
}

WrenchStampedMsg::WrenchStampedMsg(const char* frame_id) noexcept : frame_(frame_id) {
  msg_.header.frame_id = frame_.c_str();
}

void WrenchStampedMsg::fill(std::int64_t stamp_ns, const Wrench& w) noexcept {
  stamp(stamp_ns, msg_.header.stamp);
  put(w.f_B_N, msg_.wrench.force);
  put(w.tau_B_Nm, msg_.wrench.torque);
}

void WrenchStampedMsg::fill_disturbance(std::int64_t stamp_ns, const Disturbance& d,
                                        const Quat& q_WB) noexcept {
  stamp(stamp_ns, msg_.header.stamp);
  put(q_WB.conjugate() * d.df_W_N, msg_.wrench.force);  // Δf_B = R(q)ᵀ Δf_W
  put(d.dtau_B_Nm, msg_.wrench.torque);
}

JointStateMsg::JointStateMsg() noexcept {
  msg_.header.frame_id = frame_.c_str();
  for (std::size_t i = 0; i < kMaxJoints; ++i) name_ptrs_[i] = names_[i].data();
  msg_.name = {kMaxJoints, 0, name_ptrs_.data(), false};
  msg_.position = {kMaxJoints, 0, position_.data(), false};
  msg_.velocity = {kMaxJoints, 0, velocity_.data(), false};
  msg_.effort = {0, 0, nullptr, false};
}

void JointStateMsg::fill(const hal::ActuatorCommand& cmd) noexcept {
  stamp(cmd.stamp_ns, msg_.header.stamp);
  const std::size_t units = cmd.n_units < 0 ? 0 : static_cast<std::size_t>(cmd.n_units);
  const std::size_t rotors = cmd.n_rotors < 0 ? 0 : static_cast<std::size_t>(cmd.n_rotors);
  const std::size_t nu = units < static_cast<std::size_t>(kMaxTiltUnits) ? units : kMaxTiltUnits;
  const std::size_t nr = rotors < static_cast<std::size_t>(kMaxRotors) ? rotors : kMaxRotors;
  std::size_t k = 0;
  for (std::size_t i = 0; i < nu; ++i, ++k) {
    std::snprintf(names_[k].data(), names_[k].size(), "tilt_%zu", i);
    position_[k] = cmd.tilt_rad[i];
    velocity_[k] = 0.0;
  }
  for (std::size_t j = 0; j < nr; ++j, ++k) {
    std::snprintf(names_[k].data(), names_[k].size(), "rotor_%zu", j);
    position_[k] = 0.0;
    velocity_[k] = cmd.rotor_speed_rad_s[j];
  }
  const auto n = static_cast<std::uint32_t>(k);
  msg_.name._length = n;
  msg_.position._length = n;
  msg_.velocity._length = n;
}

PathMsg::PathMsg(const char* frame_id) noexcept : frame_(frame_id) {
  msg_.header.frame_id = frame_.c_str();
  for (auto& p : poses_) {
    p.header.frame_id = frame_.c_str();
    p.pose.orientation.w = 1.0;
  }
  msg_.poses = {kMaxPoses, 0, poses_.data(), false};
}

bool PathMsg::fill(const std::int64_t* stamp_ns, const RigidBodyState* x, std::size_t n) noexcept {
  if (n > kMaxPoses) return false;
  for (std::size_t i = 0; i < n; ++i) {
    stamp(stamp_ns[i], poses_[i].header.stamp);
    put_pose(x[i].p_W_m, x[i].q_WB, poses_[i].pose);
  }
  if (n > 0) msg_.header.stamp = poses_[0].header.stamp;
  msg_.poses._length = static_cast<std::uint32_t>(n);
  return true;
}

StatusMsg::StatusMsg(const char* name, const char* hardware_id) noexcept {
  copy_text(name_, name);
  copy_text(hw_, hardware_id);
  msg_.name = name_.data();
  msg_.hardware_id = hw_.data();
  msg_.message = message_.data();
  for (std::size_t i = 0; i < kMaxValues; ++i) kv_[i] = {keys_[i].data(), values_[i].data()};
  msg_.values = {kMaxValues, 0, kv_.data(), false};
}

void StatusMsg::reset(std::uint8_t level, const char* message) noexcept {
  msg_.level = level;
  copy_text(message_, message);
  msg_.values._length = 0;
}

bool StatusMsg::add(const char* key, const char* value) noexcept {
  const std::size_t i = msg_.values._length;
  if (i >= kMaxValues) return false;
  copy_text(keys_[i], key);
  copy_text(values_[i], value);
  msg_.values._length = static_cast<std::uint32_t>(i + 1);
  return true;
}

bool StatusMsg::add(const char* key, double value) noexcept {
  std::array<char, kValueBytes> buf{};
  std::snprintf(buf.data(), buf.size(), "%.9g", value);
  return add(key, buf.data());
}

bool StatusMsg::add(const char* key, std::int64_t value) noexcept {
  std::array<char, kValueBytes> buf{};
  std::snprintf(buf.data(), buf.size(), "%lld", static_cast<long long>(value));
  return add(key, buf.data());
}

StringMsg::StringMsg() noexcept { msg_.data = text_.data(); }

bool StringMsg::set(const char* text) noexcept { return copy_text(text_, text); }

}  // namespace omav::dds
