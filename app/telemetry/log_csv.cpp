#include "app/telemetry/log_csv.hpp"

namespace omav::telemetry {

void write_log_csv_header(std::FILE* o, int n_units, int n_rotors) {
  std::fprintf(o, "t_s,x_ref_m,y_ref_m,z_ref_m,yaw_ref_rad,pitch_ref_rad,roll_ref_rad,"
                  "x_m,y_m,z_m,yaw_rad,pitch_rad,roll_rad,vx_ref_m_s,vy_ref_m_s,vz_ref_m_s,"
                  "vx_m_s,vy_m_s,vz_m_s,wx_ref_rad_s,wy_ref_rad_s,wz_ref_rad_s,wx_rad_s,wy_rad_s,wz_rad_s,"
                  "fx_N,fy_N,fz_N,tx_Nm,ty_Nm,tz_Nm,dfx_N_s,dfy_N_s,dfz_N_s,dtx_Nm_s,dty_Nm_s,dtz_Nm_s,"
                  "dist_hat_fx_N,dist_hat_fy_N,dist_hat_fz_N,dist_hat_tx_Nm,dist_hat_ty_Nm,dist_hat_tz_Nm,"
                  "dist_fx_N,dist_fy_N,dist_fz_N,dist_tx_Nm,dist_ty_Nm,dist_tz_Nm,"
                  "tilt_cmd_rate_rad_s,saturated,controller_status");
  for (int k = 0; k < n_rotors; ++k) std::fprintf(o, ",rotor%d_rad_s", k);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",tilt%d_cmd_rad", i);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",tilt%d_rad", i);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",tilt%d_rate_eq8_rad_s", i);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",tilt%d_rate_rad_s", i);
  std::fprintf(o, ",mode\n");
}

void write_log_csv_row(std::FILE* o, const flight::LogSample& s, int n_units, int n_rotors) {
  auto v3 = [o](const Vec3& v) { std::fprintf(o, ",%.6g,%.6g,%.6g", v.x(), v.y(), v.z()); };
  auto v6 = [o](const Vec6& v) {
    for (int k = 0; k < 6; ++k) std::fprintf(o, ",%.6g", v(k));
  };
  std::fprintf(o, "%.4f", s.t_s);
  v3(s.p_ref_W_m); v3(s.euler_ref_rad); v3(s.p_W_m); v3(s.euler_rad);
  v3(s.v_ref_W_m_s); v3(s.v_W_m_s); v3(s.w_ref_B_rad_s); v3(s.w_B_rad_s);
  v6(s.wrench_cmd); v6(s.wrench_rate_cmd); v6(s.disturbance_hat); v6(s.disturbance_true);
  std::fprintf(o, ",%.6g,%d,%d", s.tilt_cmd_rate_rad_s, s.saturated ? 1 : 0, s.controller_status);
  for (int k = 0; k < n_rotors; ++k) std::fprintf(o, ",%.6g", s.rotor_speed_rad_s[static_cast<std::size_t>(k)]);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",%.6g", s.tilt_cmd_rad[static_cast<std::size_t>(i)]);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",%.6g", s.tilt_rad[static_cast<std::size_t>(i)]);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",%.6g", s.tilt_rate_eq8_rad_s[static_cast<std::size_t>(i)]);
  for (int i = 0; i < n_units; ++i) std::fprintf(o, ",%.6g", s.tilt_rate_rad_s[static_cast<std::size_t>(i)]);
  std::fprintf(o, ",%d\n", s.mode);
}

}  // namespace omav::telemetry
