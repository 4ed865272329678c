#include "drivers/udp_state/state_checks.hpp"

#include <arpa/inet.h>

#include <cmath>
#include <cstdlib>

namespace omav::drivers::udp_state {

namespace {
// |v| <= lim, false for NaN/inf (a squared norm overflows to inf for 1e308, which fails too).
template <typename V>
bool within(const V& v, double lim) noexcept {
  return v.squaredNorm() <= lim * lim;
}
}  // namespace

Implausible check_plausible(const RigidBodyState& x, const PlausibilityLimits& lim) noexcept {
  if (!within(x.p_W_m, lim.max_position_m)) return Implausible::kPosition;
  if (!within(x.v_B_m_s, lim.max_velocity_m_s)) return Implausible::kVelocity;
  if (!within(x.w_B_rad_s, lim.max_rate_rad_s)) return Implausible::kRate;
  const double n = x.q_WB.coeffs().norm();
  if (!(std::abs(n - 1.0) <= lim.max_quat_norm_error)) return Implausible::kQuaternion;
  return Implausible::kNone;
}

StampVerdict check_stamp(std::int64_t stamp_ns, std::int64_t now_ns, const StampLimits& lim) noexcept {
  std::int64_t age = 0;
  if (__builtin_sub_overflow(now_ns, stamp_ns, &age))
    return stamp_ns > now_ns ? StampVerdict::kFuture : StampVerdict::kTooOld;
  if (age < -lim.future_tolerance_ns) return StampVerdict::kFuture;
  if (age > lim.max_age_ns) return StampVerdict::kTooOld;
  return StampVerdict::kOk;
}

bool source_allowed(const SourceFilter& f, std::uint32_t addr_host, std::uint16_t port) noexcept {
  return f.any || (addr_host == f.addr_host && (f.port == 0 || port == f.port));
}

bool parse_source(const std::string& text, SourceFilter& out, std::string* error) {
  const auto bad = [&](const std::string& why) {
    if (error != nullptr) *error = "'" + text + "': " + why + " (expected any, A.B.C.D or A.B.C.D:PORT)";
    return false;
  };
  if (text == "any") {
    out = SourceFilter{};
    return true;
  }
  const auto colon = text.find(':');
  const std::string host = text.substr(0, colon);
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) return bad("not an IPv4 address");
  SourceFilter f;
  f.any = false;
  f.addr_host = ntohl(a.s_addr);
  if (colon != std::string::npos) {
    const std::string ps = text.substr(colon + 1);
    char* end = nullptr;
    const long p = ps.empty() ? 0 : std::strtol(ps.c_str(), &end, 10);
    if (ps.empty() || ps.find_first_not_of("0123456789") != std::string::npos || p < 1 || p > 65535)
      return bad("port not in 1..65535");
    f.port = static_cast<std::uint16_t>(p);
  }
  out = f;
  return true;
}

}  // namespace omav::drivers::udp_state
