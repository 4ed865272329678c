#pragma once
// Helpers of the omav_sim --mission lock-step tests (mission_flight_test.cpp,
// mission_command_test.cpp): a folder per test for its mission and trajectory files, the
// exported figure eight, the heap hook, the events of a run, tracking errors, the per-tick
// reference changes of the continuity criterion, the planning bounds the go-to tests run in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "app/config/scenario_config.hpp"
#include "app/ops/command_text.hpp"
#include "app/omav_sim/sim_runner.hpp"
#include "app/trajectory/trajectory_export.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::simrun::missiontest {

using flight::CommandRefusal;
using flight::Mode;
using flight::ModeCause;
using flight::OperatorVerb;

namespace fs = std::filesystem;

inline const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
inline constexpr double kTick_s = 0.005;  // allocation period (200 Hz): one log row, one command per tick

inline config::YamlNode root() { return config::YamlNode::load_file(kConfig); }

// A fresh folder for one test's files, named after the test.
inline std::string test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  std::replace(name.begin(), name.end(), '/', '_');
  const fs::path d = fs::path(OMAV_BINARY_DIR) / "mission_test" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

inline std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream f(path);
  f << text;
  return path;
}

// The new-user step: the built-in figure eight exported as omav_sim --export-trajectory
// does (all columns, 100 Hz, the scenario's 30 s).
inline std::string export_figure8(const std::string& dir) {
  const config::YamlNode r = root();
  const config::Scenario sc = config::parse_scenario(r, "figure8");
  trajectory::ExportOptions eo;
  eo.duration_s = sc.duration_s;
  const std::string path = dir + "/fig8.csv";
  trajectory::export_trajectory_file(*sc.reference, eo, path);
  return path;
}

struct HeapCtx {
  std::size_t start{0}, count{0};
  int begins{0};
};
inline void heap_hook(bool begin, void* p) {
  auto* c = static_cast<HeapCtx*>(p);
  if (begin) {
    ++c->begins;
    c->start = test::heap_allocations();
  } else {
    c->count = test::heap_allocations() - c->start;
  }
}

inline SimOptions mission_options(const std::string& mission_path) {
  SimOptions o;
  o.mission = mission_path;
  o.controller = "nmpc-ekf";  // the acceptance set: nmpc-ekf, default disturbances
  return o;
}

inline std::vector<MissionEvent> commands(const SimRun& r) {
  std::vector<MissionEvent> v;
  for (const auto& e : r.events)
    if (e.is_command) v.push_back(e);
  return v;
}
inline std::vector<MissionEvent> mode_changes(const SimRun& r) {
  std::vector<MissionEvent> v;
  for (const auto& e : r.events)
    if (!e.is_command) v.push_back(e);
  return v;
}
inline const MissionEvent* first_mode(const SimRun& r, Mode m) {
  for (const auto& e : r.events)
    if (!e.is_command && e.mode == m) return &e;
  return nullptr;
}

inline double wrap_pi(double a) { return std::remainder(a, 2.0 * M_PI); }

// Position (m) and attitude (deg, per ZYX Euler axis) RMSE of the rows that pass `keep`,
// against the log's own reference columns (as telemetry::compute_tracking does).
struct Rmse {
  Vec3 p_m{Vec3::Zero()}, att_deg{Vec3::Zero()};
  std::size_t n{0};
};
template <class Keep>
Rmse tracking_rmse(const SimRun& r, Keep keep) {
  Rmse e;
  for (const auto& s : r.log.samples()) {
    if (!keep(s)) continue;
    for (int k = 0; k < 3; ++k) {
      const double dp = s.p_W_m(k) - s.p_ref_W_m(k);
      const double da = wrap_pi(s.euler_rad(k) - s.euler_ref_rad(k)) * 180.0 / M_PI;
      e.p_m(k) += dp * dp;
      e.att_deg(k) += da * da;
    }
    ++e.n;
  }
  if (e.n > 0) {
    e.p_m = (e.p_m / static_cast<double>(e.n)).cwiseSqrt();
    e.att_deg = (e.att_deg / static_cast<double>(e.n)).cwiseSqrt();
  }
  return e;
}

// The planning bounds the go-to and blend plans are made in: the configured ones, and the
// configured ones with the lateral force-rate bound lowered to 100 N/s. Why the second: with
// the default nmpc.bounds.force_rate_max_B_N_s (200 N/s per axis), a plan may ask for a
// lateral force rate of 0.8 × 200 = 160 N/s, which the tilt servos (3 rad/s) cannot produce at
// hover thrust: six units tilting about their arms (0°, 60°, ..., 300°) at T ≈ 44 N / 6 each
// give at most ḟ_x = α̇ T Σ|sin θ_i| ≈ 3 · 7.4 · 3.46 ≈ 76 N/s and ḟ_y = α̇ T Σ|cos θ_i| ≈ 88 N/s.
// The 1.45 s go-to and the 1 s switch blend of mission_flight_test.cpp then diverge and the
// vehicle crashes (with vehicle.tilt_rate_limit_rad_s = 10 the same plans fly): a defect,
// which their ConfiguredBounds cases show.
struct PlanBounds {
  const char* name;
  const char* override_text;  // "" = the configured bounds
};
inline config::YamlNode root_with(const PlanBounds& b) {
  config::YamlNode r = root();
  if (b.override_text[0] != '\0') r.set_override(b.override_text);
  return r;
}
inline constexpr PlanBounds kPlanBounds[] = {
    {"ConfiguredBounds", ""}, {"LateralForceRate100", "nmpc.bounds.force_rate_max_B_N_s=[100.0,100.0,200.0]"}};
inline std::string bounds_name(const ::testing::TestParamInfo<PlanBounds>& i) { return i.param.name; }
inline void PrintTo(const PlanBounds& b, std::ostream* os) { *os << b.name; }

inline void expect_refused(const MissionEvent& e, const char* reason, const std::string& detail_part = "") {
  const std::string text = ops::reply_text(e.reply);
  EXPECT_FALSE(e.reply.accepted()) << "line " << e.line << ": " << ops::command_text(e.command) << " -> " << text;
  EXPECT_EQ(text.rfind(std::string("refused: ") + reason + ": ", 0), 0u)
      << "line " << e.line << ": " << ops::command_text(e.command) << " -> " << text;
  if (!detail_part.empty()) {
    EXPECT_NE(text.find(detail_part), std::string::npos) << "line " << e.line << ": " << text << " lacks '" << detail_part
                                                         << "'";
  }
}
inline void expect_accepted(const MissionEvent& e) {
  EXPECT_TRUE(e.reply.accepted()) << "line " << e.line << ": " << ops::command_text(e.command) << " -> "
                                  << ops::reply_text(e.reply);
}

// Per-tick changes of the logged reference: position, velocity, and the finite-difference
// acceleration a ≈ Δv/Δt and angular acceleration ω̇ ≈ Δω/Δt. The feed-forward wrench
// (core/reference/wrench_demand.hpp: f_B = m Rᵀ(a − g), τ_B = J ω̇ + ω × Jω) is a continuous
// function of (q, ω, a, ω̇): no jump in those, no jump in it.
struct RefSteps {
  double p{0.0}, v{0.0}, a{0.0}, w{0.0}, wdot{0.0}, att{0.0};
};
inline RefSteps ref_step(const std::vector<flight::LogSample>& r, std::size_t i) {
  // Needs i ≥ 2 (two differences for the accelerations).
  auto acc = [&](std::size_t j) { return Vec3((r[j].v_ref_W_m_s - r[j - 1].v_ref_W_m_s) / kTick_s); };
  auto wdot = [&](std::size_t j) { return Vec3((r[j].w_ref_B_rad_s - r[j - 1].w_ref_B_rad_s) / kTick_s); };
  RefSteps d;
  d.p = (r[i].p_ref_W_m - r[i - 1].p_ref_W_m).norm();
  d.v = (r[i].v_ref_W_m_s - r[i - 1].v_ref_W_m_s).norm();
  d.a = (acc(i) - acc(i - 1)).norm();
  d.w = (r[i].w_ref_B_rad_s - r[i - 1].w_ref_B_rad_s).norm();
  d.wdot = (wdot(i) - wdot(i - 1)).norm();
  Vec3 de;
  for (int k = 0; k < 3; ++k) de(k) = wrap_pi(r[i].euler_ref_rad(k) - r[i - 1].euler_ref_rad(k));
  d.att = de.norm();
  return d;
}

}  // namespace omav::simrun::missiontest
