#pragma once
// Checks a decoded state sample must pass before UdpStateInput uses it (issue 15): physical
// plausibility of every field, the stamp against this machine's CLOCK_MONOTONIC at receive,
// and the sender's address. Parameters and their defaults; parse_source() for the config.
// check_*() are pure, noexcept, no heap (real-time safe); parse_source() is start-up only.
#include <cstdint>
#include <string>

#include "core/model/rigid_body.hpp"

namespace omav::drivers::udp_state {

/// Norm limits; a non-finite value fails the limit of its field.
struct PlausibilityLimits {
  double max_position_m{1000.0};    // |p_W|
  double max_velocity_m_s{50.0};    // |v_B|
  double max_rate_rad_s{35.0};      // |w_B| (2000 deg/s, a typical gyro's range)
  double max_quat_norm_error{0.05};  // | |q_WB| - 1 | (a zero quaternion has error 1)
};

enum class Implausible { kNone, kPosition, kVelocity, kRate, kQuaternion };
/// The first field (in the order above) outside its limit, or kNone.
Implausible check_plausible(const RigidBodyState& x, const PlausibilityLimits& lim) noexcept;

/// age = receive time − stamp. Rejected: age < −future_tolerance (stamped in the future) or
/// age > max_age. Exact for every int64 pair (INT64_MAX, INT64_MIN: no overflow).
struct StampLimits {
  std::int64_t future_tolerance_ns{2'000'000};  // sender and receiver share the host's clock
  std::int64_t max_age_ns{100'000'000};         // > 3x the failsafe's stale time (30 ms)
};
enum class StampVerdict { kOk, kFuture, kTooOld };
StampVerdict check_stamp(std::int64_t stamp_ns, std::int64_t now_ns, const StampLimits& lim) noexcept;

/// Accept datagrams from this IPv4 address (and port, if non-zero) only; any = no restriction.
struct SourceFilter {
  bool any{true};
  std::uint32_t addr_host{0};  // host byte order
  std::uint16_t port{0};       // 0: any port
};
bool source_allowed(const SourceFilter& f, std::uint32_t addr_host, std::uint16_t port) noexcept;
/// "any", "A.B.C.D" or "A.B.C.D:PORT" (PORT 1..65535). False with *error saying what was
/// expected.
bool parse_source(const std::string& text, SourceFilter& out, std::string* error);

}  // namespace omav::drivers::udp_state
