#pragma once
// builtin_interfaces/msg/Time and Duration (int32 sec, uint32 nanosec, nanosec < 1e9) <->
// int64 nanoseconds. noexcept, allocation-free.
#include <cstdint>

namespace omav::dds {

inline constexpr std::uint32_t kNanosecPerSec = 1000000000u;

/// sec·1e9 + nanosec; false when nanosec ≥ 1e9 (not a normalised ROS 2 time).
inline bool ros_time_to_ns(std::int32_t sec, std::uint32_t nanosec, std::int64_t& out_ns) noexcept {
  if (nanosec >= kNanosecPerSec) return false;
  out_ns = static_cast<std::int64_t>(sec) * kNanosecPerSec + static_cast<std::int64_t>(nanosec);
  return true;
}

/// The normalised (sec, nanosec) of t_ns (floor division: −1 ns is sec −1, nanosec 999999999).
/// Saturates at the int32 range of sec.
inline void ns_to_ros_time(std::int64_t t_ns, std::int32_t& sec, std::uint32_t& nanosec) noexcept {
  constexpr std::int64_t kNs = kNanosecPerSec;
  std::int64_t s = t_ns / kNs;
  std::int64_t r = t_ns % kNs;
  if (r < 0) {
    r += kNs;
    --s;
  }
  if (s > INT32_MAX) {
    s = INT32_MAX;
    r = kNs - 1;
  } else if (s < INT32_MIN) {
    s = INT32_MIN;
    r = 0;
  }
  sec = static_cast<std::int32_t>(s);
  nanosec = static_cast<std::uint32_t>(r);
}

}  // namespace omav::dds
