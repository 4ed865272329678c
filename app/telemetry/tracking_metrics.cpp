#include "app/telemetry/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace omav::telemetry {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Linear-interpolated quantile of a sorted series (the "type 7" definition used by numpy
// and matplotlib's box plots).
double quantile_sorted(const std::vector<double>& s, double q) {
  if (s.empty()) return 0.0;
  const double pos = q * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (pos - static_cast<double>(lo)) * (s[hi] - s[lo]);
}
}  // namespace

AxisStats axis_stats(std::vector<double> e) {
  AxisStats a;
  if (e.empty()) return a;
  double ss = 0.0;
  std::vector<double> abs_e(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    ss += e[i] * e[i];
    abs_e[i] = std::abs(e[i]);
    a.max_abs = std::max(a.max_abs, abs_e[i]);
  }
  a.rmse = std::sqrt(ss / static_cast<double>(e.size()));
  std::sort(e.begin(), e.end());
  std::sort(abs_e.begin(), abs_e.end());
  a.median_abs = quantile_sorted(abs_e, 0.5);
  a.iqr = quantile_sorted(e, 0.75) - quantile_sorted(e, 0.25);
  return a;
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.p50 = quantile_sorted(v, 0.5);
  p.p99 = quantile_sorted(v, 0.99);
  p.max = v.back();
  return p;
}

void compute_tracking(const RunLog& log, int n_units, RunMetrics& m) {
  const auto& s = log.samples();
  std::vector<double> ep[3], ea[3], eang;
  std::size_t saturated = 0;
  double power_sum = 0.0;
  for (const LogSample& x : s) {
    for (int k = 0; k < 3; ++k) {
      ep[k].push_back(x.p_W_m(k) - x.p_ref_W_m(k));
      ea[k].push_back(wrap_pi(x.euler_rad(k) - x.euler_ref_rad(k)) * kRadToDeg);
    }
    eang.push_back(attitude_error_angle_rad(x.q_ref_WB, x.q_WB) * kRadToDeg);
    if (x.saturated) ++saturated;
    power_sum += x.rotor_power_W;
    m.max_tilt_rate_rad_s = std::max(m.max_tilt_rate_rad_s, x.tilt_cmd_rate_rad_s);
    for (int i = 0; i < n_units; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      m.max_tilt_rate_eq8_rad_s = std::max(m.max_tilt_rate_eq8_rad_s, std::abs(x.tilt_rate_eq8_rad_s[ii]));
      m.max_servo_rate_rad_s = std::max(m.max_servo_rate_rad_s, std::abs(x.tilt_rate_rad_s[ii]));
    }
  }
  for (int k = 0; k < 3; ++k) {
    m.position[k] = axis_stats(ep[k]);
    m.attitude[k] = axis_stats(ea[k]);
  }
  m.attitude_angle = axis_stats(eang);
  m.samples = s.size();
  m.saturated_fraction = s.empty() ? 0.0 : static_cast<double>(saturated) / static_cast<double>(s.size());
  m.mean_rotor_power_W = s.empty() ? 0.0 : power_sum / static_cast<double>(s.size());
  m.duration_s = s.empty() ? 0.0 : s.back().t_s - s.front().t_s;
}

void write_metrics_json(const RunMetrics& m, const std::string& path) {
  using nlohmann::json;
  auto pos = [&](double AxisStats::*f) {
    return json{{"x", m.position[0].*f}, {"y", m.position[1].*f}, {"z", m.position[2].*f}};
  };
  auto att = [&](double AxisStats::*f) {
    return json{{"yaw", m.attitude[0].*f}, {"pitch", m.attitude[1].*f}, {"roll", m.attitude[2].*f}};
  };
  json j;
  j["scenario"] = m.scenario;
  j["controller"] = m.controller;
  j["disturbance"] = m.disturbance;
  j["position_rmse_m"] = pos(&AxisStats::rmse);
  j["attitude_rmse_deg"] = att(&AxisStats::rmse);
  j["position_median_abs_m"] = pos(&AxisStats::median_abs);
  j["attitude_median_abs_deg"] = att(&AxisStats::median_abs);
  j["position_iqr_m"] = pos(&AxisStats::iqr);
  j["attitude_iqr_deg"] = att(&AxisStats::iqr);
  j["position_max_abs_m"] = pos(&AxisStats::max_abs);
  j["attitude_error_angle_deg"] = {{"rmse", m.attitude_angle.rmse},
                                   {"median", m.attitude_angle.median_abs},
                                   {"max", m.attitude_angle.max_abs}};
  j["attitude_max_abs_deg"] = att(&AxisStats::max_abs);
  j["max_tilt_rate_rad_s"] = m.max_tilt_rate_rad_s;
  j["max_tilt_rate_eq8_rad_s"] = m.max_tilt_rate_eq8_rad_s;
  j["max_servo_rate_rad_s"] = m.max_servo_rate_rad_s;
  j["tilt_rate_limit_rad_s"] = m.tilt_rate_limit_rad_s;
  j["saturated_fraction"] = m.saturated_fraction;
  j["mean_rotor_power_W"] = m.mean_rotor_power_W;
  j["compute_ms"] = {{"p50", m.compute_ms.p50}, {"p99", m.compute_ms.p99}, {"max", m.compute_ms.max}};
  j["deadline_misses"] = m.deadline_misses;
  j["state_samples_rejected"] = m.state_samples_rejected;
  j["observer_twist_nis"] = {{"over_gate", m.twist_nis_over_gate}, {"max", m.twist_nis_max}};
  j["nmpc_not_converged"] = m.nmpc_not_converged;
  j["nmpc_deadline_exits"] = m.nmpc_deadline_exits;
  j["duration_s"] = m.duration_s;
  j["samples"] = m.samples;
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("error writing " + path);
}

std::string format_table(const RunMetrics& m) {
  char buf[256];
  std::string out;
  std::snprintf(buf, sizeof buf, "scenario %s, controller %s, %.1f s\n", m.scenario.c_str(),
                m.controller.c_str(), m.duration_s);
  out += buf;
  out += "axis         median_abs        IQR       RMSE        max\n";
  const char* pn[3] = {"x [m]", "y [m]", "z [m]"};
  const char* an[3] = {"yaw [deg]", "pitch [deg]", "roll [deg]"};
  for (int k = 0; k < 3; ++k) {
    const AxisStats& a = m.position[k];
    std::snprintf(buf, sizeof buf, "%-11s %11.4f %10.4f %10.4f %10.4f\n", pn[k], a.median_abs, a.iqr, a.rmse, a.max_abs);
    out += buf;
  }
  for (int k = 0; k < 3; ++k) {
    const AxisStats& a = m.attitude[k];
    std::snprintf(buf, sizeof buf, "%-11s %11.3f %10.3f %10.3f %10.3f\n", an[k], a.median_abs, a.iqr, a.rmse, a.max_abs);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "%-11s %11.3f %10.3f %10.3f %10.3f   (geodesic |Log(q_ref^-1 q)|)\n", "angle [deg]",
                m.attitude_angle.median_abs, m.attitude_angle.iqr, m.attitude_angle.rmse, m.attitude_angle.max_abs);
  out += buf;
  std::snprintf(buf, sizeof buf, "max tilt rate %.2f rad/s (commanded; eq. 8: %.2f; servo: %.2f) vs limit %.2f rad/s\n",
                m.max_tilt_rate_rad_s, m.max_tilt_rate_eq8_rad_s, m.max_servo_rate_rad_s, m.tilt_rate_limit_rad_s);
  out += buf;
  std::snprintf(buf, sizeof buf, "saturated %.1f %% of the time, mean rotor shaft power %.1f W\n",
                100.0 * m.saturated_fraction, m.mean_rotor_power_W);
  out += buf;
  std::snprintf(buf, sizeof buf, "observer twist NIS above the gate %llu times, max %.1f\n",
                static_cast<unsigned long long>(m.twist_nis_over_gate), m.twist_nis_max);
  out += buf;
  std::snprintf(buf, sizeof buf, "controller compute p50 %.3f ms, p99 %.3f ms, max %.3f ms, deadline misses %llu\n",
                m.compute_ms.p50, m.compute_ms.p99, m.compute_ms.max,
                static_cast<unsigned long long>(m.deadline_misses));
  out += buf;
  std::snprintf(buf, sizeof buf, "NMPC QP ended early on %llu ticks (feedback time budget: %llu)\n",
                static_cast<unsigned long long>(m.nmpc_not_converged),
                static_cast<unsigned long long>(m.nmpc_deadline_exits));
  out += buf;
  return out;
}

}  // namespace omav::telemetry
