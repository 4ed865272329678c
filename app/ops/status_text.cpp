#include "app/ops/status_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace omav::ops {

namespace {
// printf writes a NaN with its sign bit as "-nan" (x86's default NaN, e.g. 0/0, has it set);
// unknown numbers are documented as "nan".
double nan_unsigned(double x) { return std::isnan(x) ? std::fabs(x) : x; }

std::string field(const char* s, std::size_t cap) {
  const std::size_t n = strnlen(s, cap);
  return n == 0 ? std::string("-") : std::string(s, n);
}
}  // namespace

std::string status_text(const StatusSnapshot& s) {
  char b[1024];
  const Quat& q = s.q_WB;
  // Yaw of the ZYX Euler angles of q_WB (heading of the body x axis in the world frame).
  const double yaw_deg =
      std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z())) * 180.0 / M_PI;
  std::snprintf(b, sizeof b,
                "t_s: %.3f\nmode: %s\narmed: %s\nstate_valid: %s\nstate_age_s: %.3f\n"
                "position_W_m: %.3f %.3f %.3f\nattitude_WB: %.4f %.4f %.4f %.4f\nyaw_deg: %.1f\n"
                "reference_W_m: %.3f %.3f %.3f\ncontroller: %s\nfailsafe: %s\n",
                nan_unsigned(s.t_s), field(s.mode, sizeof s.mode).c_str(), s.armed ? "yes" : "no",
                s.state_valid ? "yes" : "no", nan_unsigned(s.state_age_s), nan_unsigned(s.p_W_m.x()),
                nan_unsigned(s.p_W_m.y()), nan_unsigned(s.p_W_m.z()), nan_unsigned(q.w()), nan_unsigned(q.x()),
                nan_unsigned(q.y()), nan_unsigned(q.z()), nan_unsigned(yaw_deg), nan_unsigned(s.p_ref_W_m.x()),
                nan_unsigned(s.p_ref_W_m.y()), nan_unsigned(s.p_ref_W_m.z()),
                field(s.controller, sizeof s.controller).c_str(), field(s.failsafe, sizeof s.failsafe).c_str());
  std::string out = b;
  std::snprintf(b, sizeof b, "track_file: %s\nprearm_failures: 0x%X\ncommands_accepted: %llu\ncommands_refused: %llu\n",
                field(s.track_file, sizeof s.track_file).c_str(), s.prearm_failures,
                static_cast<unsigned long long>(s.commands_accepted),
                static_cast<unsigned long long>(s.commands_refused));
  return out + b;
}

}  // namespace omav::ops
