#pragma once
// One row of log.csv: what the flight step did at one allocation tick (FlightStep::allocate
// fills it), in flight time. The state columns hold the state sample the step received;
// a shell with a simulated world overwrites them with the plant's truth (apply_truth), so
// both binaries log the same columns with the same meaning. Plain data.
#include <array>
#include <cstdint>

#include "core/allocation/platform_geometry.hpp"
#include "core/model/rigid_body.hpp"

namespace omav::flight {

struct LogSample {
  double t_s{0.0};                    // flight time (s since take-off)
  Vec3 p_ref_W_m, euler_ref_rad;      // reference position, ZYX Euler [yaw pitch roll]
  Vec3 p_W_m, euler_rad;              // state (the plant's truth where there is one)
  Quat q_ref_WB{Quat::Identity()};    // reference and state attitude (the Euler angles above
  Quat q_WB{Quat::Identity()};        // are singular at ±90° pitch; metrics use these)
  Vec3 v_ref_W_m_s, v_W_m_s;
  Vec3 w_ref_B_rad_s, w_B_rad_s;
  Vec6 wrench_cmd{Vec6::Zero()};      // [f_B τ_B] commanded to the allocation
  Vec6 wrench_rate_cmd{Vec6::Zero()}; // ẇ applied with it (NMPC input u inside its segment, else 0)
  Vec6 disturbance_hat{Vec6::Zero()}; // [Δf̂_W Δτ̂_B]
  Vec6 disturbance_true{Vec6::Zero()};
  std::array<double, kMaxRotors> rotor_speed_rad_s{};     // commanded
  std::array<double, kMaxTiltUnits> tilt_cmd_rad{};
  std::array<double, kMaxTiltUnits> tilt_rad{};           // actual servo angle (truth only)
  std::array<double, kMaxTiltUnits> tilt_rate_eq8_rad_s{};
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s{};    // actual servo rate (truth only)
  double tilt_cmd_rate_rad_s{0.0};    // max over units of |Δα_cmd| / period
  bool saturated{false};
  double rotor_power_W{0.0};          // Σ k_m ω³ of the commanded rotor speeds (metrics only)
  std::uint8_t controller_status{0};
  std::uint8_t mode{0};               // flight::Mode (app/flight/mode_machine.hpp), log.csv `mode`
};

/// Ground truth of a simulated plant (log only, never used for control).
struct PlantTruth {
  double t_s{0.0};
  RigidBodyState x;
  std::array<double, kMaxTiltUnits> tilt_rad{};
  std::array<double, kMaxTiltUnits> tilt_rate_rad_s{};
  Disturbance d;
};

inline Vec6 stacked(const Disturbance& d) noexcept {
  Vec6 v;
  v << d.df_W_N, d.dtau_B_Nm;
  return v;
}

/// Replace the state columns by the plant's truth.
inline void apply_truth(LogSample& s, const PlantTruth& t) noexcept {
  s.p_W_m = t.x.p_W_m;
  s.euler_rad = euler_zyx(t.x.q_WB);
  s.q_WB = t.x.q_WB;
  s.v_W_m_s = t.x.v_W_m_s();
  s.w_B_rad_s = t.x.w_B_rad_s;
  s.tilt_rad = t.tilt_rad;
  s.tilt_rate_rad_s = t.tilt_rate_rad_s;
  s.disturbance_true = stacked(t.d);
}

}  // namespace omav::flight
