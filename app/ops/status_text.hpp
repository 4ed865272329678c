#pragma once
// The status snapshot `omav_ctl status` prints (docs/operator-protocol.md): plain fixed-size
// data that the flight side can publish lock-free (e.g. through a triple buffer) and that the
// operator server's thread formats. The fields are filled by the composer from the flight
// step; a field it does not know keeps its default and is printed as such.
#include <cstdint>
#include <limits>
#include <string>

#include "core/math/quaternion.hpp"

namespace omav::ops {

struct StatusSnapshot {
  double t_s{0.0};                      // time since omav_fc started
  char mode[24]{"unknown"};             // flight mode name (the mode machine's to_string)
  bool armed{false};
  bool state_valid{false};              // fresh valid state sample
  double state_age_s{std::numeric_limits<double>::quiet_NaN()};
  Vec3 p_W_m{Vec3::Constant(std::numeric_limits<double>::quiet_NaN())};        // measured
  Quat q_WB{Quat(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0)};   // measured
  Vec3 p_ref_W_m{Vec3::Constant(std::numeric_limits<double>::quiet_NaN())};    // reference
  char controller[16]{"unknown"};       // nmpc | pd | ...
  char failsafe[32]{"none"};            // active failsafe cause (none: nominal)
  char track_file[192]{};               // the trajectory being flown ("" none)
  std::uint32_t prearm_failures{0};     // bit set of the pre-arm checks failing now
  std::uint64_t commands_accepted{0};
  std::uint64_t commands_refused{0};
};

/// "key: value" lines, one per field, in the order above, each ending in '\n':
///   t_s: 12.345 / mode: hold / armed: yes / state_valid: yes / state_age_s: 0.004 /
///   position_W_m: 0.000 0.000 1.000 / attitude_WB: 1.0000 0.0000 0.0000 0.0000 /
///   yaw_deg: 0.0 / reference_W_m: ... / controller: nmpc / failsafe: none /
///   track_file: - / prearm_failures: 0x0 / commands_accepted: 3 / commands_refused: 1
/// Unknown numbers print as "nan". Allocates (not for real-time threads).
std::string status_text(const StatusSnapshot& s);

}  // namespace omav::ops
