// omav_sim --mission in lock-step (issue 12 item 5 and its "done when"), the flights: the new
// user's figure eight from the ground, the go-to of 2 m and 90°, a trajectory replaced
// mid-flight, hold and land from each flying mode, a second flight. Timed operator commands
// go through the flight step's mode machine, from the ground (sim.ground), as
// app/omav_sim/sim_runner.hpp plays them. Each test writes its mission and trajectory files
// into a folder of its own under the build tree and reads what happened from SimRun: the
// events (each command's reply, each mode change) and the log (one row per allocation tick
// while flying, in mission time, with the flight::Mode in `mode`). Helpers:
// tests/app/omav_sim/mission_support.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/config/nmpc_config.hpp"
#include "app/config/sim_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "core/nmpc/reference_bounds.hpp"
#include "core/reference/harmonic_reference.hpp"
#include "tests/app/omav_sim/mission_support.hpp"

namespace omav::simrun::missiontest {
namespace {

// ---------------------------------------------------------------------------------------------
// The new user's path: export the figure eight, arm → takeoff → track → land.

TEST(Mission, NewUserFliesTheExportedFigureEightFromTheGroundAndLandsAgain) {
  const std::string dir = test_dir();
  const std::string fig8 = export_figure8(dir);
  const std::string mission =
      write_file(dir, "fly.mission", "# the issue's example\n0 arm\n1 takeoff 1.0\n6 track fig8.csv\n38 land\n");
  HeapCtx heap;
  const config::YamlNode cfg = root();
  const SimRun run = run_simulation(cfg, mission_options(mission), heap_hook, &heap);

  // Every command accepted, at its time (the first allocation tick at or after it).
  const std::vector<MissionEvent> cmds = commands(run);
  ASSERT_EQ(cmds.size(), 4u);
  const OperatorVerb verbs[] = {OperatorVerb::kArm, OperatorVerb::kTakeoff, OperatorVerb::kTrack, OperatorVerb::kLand};
  const double times[] = {0.0, 1.0, 6.0, 38.0};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(cmds[i].command.verb, verbs[i]) << i;
    EXPECT_TRUE(cmds[i].reply.accepted()) << i << ": " << ops::reply_text(cmds[i].reply);
    EXPECT_NEAR(cmds[i].t_s, times[i], 1e-9) << i;
  }
  // The modes, exactly: disarmed → armed → takeoff → hold → track → hold → land → disarmed.
  const std::vector<MissionEvent> modes = mode_changes(run);
  const Mode expected[] = {Mode::kArmed, Mode::kTakeoff, Mode::kHold, Mode::kTrack,
                           Mode::kHold,  Mode::kLand,    Mode::kDisarmed};
  ASSERT_EQ(modes.size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(modes[i].mode, expected[i]) << i;
  EXPECT_EQ(modes[6].cause, ModeCause::kTouchdown);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(modes[i].cause, ModeCause::kNone) << i;
  // The operator's changes happen at the tick of their command; the automatic ones between.
  EXPECT_NEAR(modes[0].t_s, 0.0, 1e-9);
  EXPECT_NEAR(modes[1].t_s, 1.0, 1e-9);
  EXPECT_GT(modes[2].t_s, 1.0);
  EXPECT_LT(modes[2].t_s, 6.0);  // the 1 m climb (0.5 m/s, 0.5 m/s²) takes ≥ 3 s
  EXPECT_NEAR(modes[3].t_s, 6.0, 1e-9);
  EXPECT_GT(modes[4].t_s, 36.0);  // the 30 s file, then its stop
  EXPECT_LT(modes[4].t_s, 38.0);
  EXPECT_NEAR(modes[5].t_s, 38.0, 1e-9);
  EXPECT_GT(modes[6].t_s, 38.0 + 1.0 / 0.3);  // ≥ 1 m at ≤ 0.3 m/s descent
  EXPECT_EQ(run.events_dropped, 0u);

  // On the ground at the end, rotors stopped: the last row (the tick before touchdown's
  // disarm) rests at sim.ground.z_m; the last tick's output source is zero commands.
  const sim::PlantParams pp = config::parse_sim(cfg, config::parse_vehicle(cfg), true);
  ASSERT_FALSE(run.log.samples().empty());
  const auto& last = run.log.samples().back();
  EXPECT_NEAR(last.p_W_m.z(), pp.ground.z_m, 1e-9);
  EXPECT_EQ(last.mode, static_cast<std::uint8_t>(Mode::kLand));
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(run.status.alloc.source, flight::ControlSource::kZero);
  EXPECT_FALSE(run.status.alloc.flying);
  EXPECT_EQ(run.log.dropped(), 0u);

  // The heap stays untouched inside the timed loop (commands, plans, trajectory slots, log).
  EXPECT_EQ(heap.begins, 1);
  EXPECT_EQ(heap.count, 0u);

  // The track phase (mode track: the 1 s blend in from the hover, the file, the 1 s stop)
  // tracks like the same file flown by --trajectory (same controller and disturbances): per
  // axis within 1.5× its RMSE. Measured: mission p [2.7 2.3 1.0] mm, att [0.041 0.042 0.044]°;
  // --trajectory p [2.8 2.5 1.4] mm, att [0.071 0.042 0.043]°.
  SimOptions t = mission_options("");
  t.mission.clear();
  t.trajectory = fig8;
  const SimRun flown = run_simulation(cfg, t);
  const Rmse ref = tracking_rmse(flown, [](const auto&) { return true; });
  const Rmse trk = tracking_rmse(run, [](const auto& s) { return s.mode == static_cast<std::uint8_t>(Mode::kTrack); });
  EXPECT_GT(trk.n, static_cast<std::size_t>(30.0 / kTick_s));
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(trk.p_m(k), 1.5 * ref.p_m(k)) << k << " trajectory run " << ref.p_m(k);
    EXPECT_LE(trk.att_deg(k), 1.5 * ref.att_deg(k)) << k << " trajectory run " << ref.att_deg(k);
  }
  std::printf("track-phase RMSE mission  p [%.4f %.4f %.4f] m  att [%.3f %.3f %.3f] deg\n", trk.p_m(0), trk.p_m(1),
              trk.p_m(2), trk.att_deg(0), trk.att_deg(1), trk.att_deg(2));
  std::printf("--trajectory   RMSE       p [%.4f %.4f %.4f] m  att [%.3f %.3f %.3f] deg\n", ref.p_m(0), ref.p_m(1),
              ref.p_m(2), ref.att_deg(0), ref.att_deg(1), ref.att_deg(2));
}

// ---------------------------------------------------------------------------------------------
// A go-to from hover to a pose 2 m and 90° of yaw away: every commanded wrench and wrench
// rate inside the NMPC bounds over the whole run (ground, climb, go-to, hold), the reference
// ends at the target at rest, and the vehicle settles.

struct BoundsUse {
  double f{0.0}, tau{0.0}, fdot{0.0}, taudot{0.0};  // max over rows of |value| / bound
  double fdot_fd{0.0}, taudot_fd{0.0};              // the same for Δw/Δt between rows
};

// value / bound per component, the worst over the log: the commanded wrench [f_B τ_B] against
// the box bounds (eq. 15, f_min ≤ f ≤ f_max, |τ| ≤ τ_max) and the wrench rate applied with it
// (the NMPC's input u, eq. 14) against the rate bounds.
BoundsUse bounds_use(const SimRun& r, const WrenchBounds& b) {
  BoundsUse u;
  for (const auto& s : r.log.samples()) {
    for (int k = 0; k < 3; ++k) {
      const double f = s.wrench_cmd(k);
      u.f = std::max(u.f, f >= 0.0 ? f / b.f_max_B_N(k) : f / b.f_min_B_N(k));
      u.tau = std::max(u.tau, std::abs(s.wrench_cmd(3 + k)) / b.tau_max_B_Nm(k));
      u.fdot = std::max(u.fdot, std::abs(s.wrench_rate_cmd(k)) / b.fdot_max_B_N_s(k));
      u.taudot = std::max(u.taudot, std::abs(s.wrench_rate_cmd(3 + k)) / b.taudot_max_B_Nm_s(k));
    }
  }
  // The rate the commanded wrench actually changes at, tick to tick (what the actuators see).
  const auto& rows = r.log.samples();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double dt = rows[i].t_s - rows[i - 1].t_s;
    if (std::abs(dt - kTick_s) > 1e-9) continue;  // a gap (not flying between)
    const Vec6 rate = (rows[i].wrench_cmd - rows[i - 1].wrench_cmd) / dt;
    for (int k = 0; k < 3; ++k) {
      u.fdot_fd = std::max(u.fdot_fd, std::abs(rate(k)) / b.fdot_max_B_N_s(k));
      u.taudot_fd = std::max(u.taudot_fd, std::abs(rate(3 + k)) / b.taudot_max_B_Nm_s(k));
    }
  }
  return u;
}

class MissionGoto : public ::testing::TestWithParam<PlanBounds> {};

TEST_P(MissionGoto, TwoMetresAndAQuarterTurnStayInsideTheBoundsAndSettle) {
  const std::string dir = test_dir();
  // Hover 1 m above the ground start (0, 0, 0, yaw 0: config sim.ground); the target is 2 m
  // along x at the same height, yaw +90°.
  const double yaw_target = 1.5708;
  const Vec3 p_target(2.0, 0.0, 1.0);
  const std::string mission = write_file(dir, "goto.mission", "0 arm\n1 takeoff 1.0\n6 goto 2 0 1 1.5708\n");
  SimOptions o = mission_options(mission);
  o.duration_s = 25.0;
  const config::YamlNode cfg = root_with(GetParam());
  const SimRun run = run_simulation(cfg, o);
  const std::vector<MissionEvent> cmds = commands(run);
  ASSERT_EQ(cmds.size(), 3u);
  for (const auto& c : cmds) EXPECT_TRUE(c.reply.accepted()) << ops::reply_text(c.reply);
  std::printf("%s\n", ops::reply_text(cmds[2].reply).c_str());
  const MissionEvent* go = first_mode(run, Mode::kGoto);
  ASSERT_NE(go, nullptr);
  EXPECT_NEAR(go->t_s, 6.0, 1e-9);
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kHold);  // goto → hold at the target
  EXPECT_EQ(run.status.alloc.reason, flight::FailsafeReason::kNone);
  EXPECT_EQ(run.status.alloc.pd_ticks, 0u);

  // Inside the NMPC's bounds (config nmpc.bounds, as omav_sim builds them) over the whole run.
  const config::VehicleConfig vehicle = config::parse_vehicle(cfg);
  const WrenchBounds b = nmpc::reference_bounds(config::parse_nmpc(cfg, vehicle.limits));
  const BoundsUse u = bounds_use(run, b);
  EXPECT_LE(u.f, 1.0 + 1e-9);
  EXPECT_LE(u.tau, 1.0 + 1e-9);
  EXPECT_LE(u.fdot, 1.0 + 1e-9);
  EXPECT_LE(u.taudot, 1.0 + 1e-9);
  EXPECT_LE(u.fdot_fd, 1.0 + 1e-6);
  EXPECT_LE(u.taudot_fd, 1.0 + 1e-6);
  std::printf("bound use over the run: force %.3f torque %.3f force rate %.3f (tick to tick %.3f) torque rate %.3f "
              "(%.3f)\n",
              u.f, u.tau, u.fdot, u.fdot_fd, u.taudot, u.taudot_fd);

  // The reference ends at the target, at rest: from t_rest on, every row's reference is it.
  const auto& rows = run.log.samples();
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(rows.back().t_s, 25.0, 1e-9);
  auto ref_at_target = [&](const flight::LogSample& s) {
    return (s.p_ref_W_m - p_target).norm() < 1e-6 && s.v_ref_W_m_s.norm() < 1e-6 &&
           std::abs(wrap_pi(s.euler_ref_rad(0) - yaw_target)) < 1e-6 && s.w_ref_B_rad_s.norm() < 1e-6 &&
           std::abs(s.euler_ref_rad(1)) < 1e-6 && std::abs(s.euler_ref_rad(2)) < 1e-6;
  };
  // Settled: within 1 cm of the target position and 1° of its yaw (truth), from then on.
  auto settled = [&](const flight::LogSample& s) {
    return (s.p_W_m - p_target).norm() < 0.01 && std::abs(wrap_pi(s.euler_rad(0) - yaw_target)) < M_PI / 180.0;
  };
  double t_rest = -1.0, t_settled = -1.0;
  for (auto it = rows.rbegin(); it != rows.rend() && ref_at_target(*it); ++it) t_rest = it->t_s;
  for (auto it = rows.rbegin(); it != rows.rend() && settled(*it); ++it) t_settled = it->t_s;
  ASSERT_GT(t_rest, 6.0) << "the reference never came to rest at the target";
  const MissionEvent* hold = nullptr;
  for (const auto& e : run.events)
    if (!e.is_command && e.mode == Mode::kHold && e.t_s > 6.0) hold = &e;
  ASSERT_NE(hold, nullptr);
  EXPECT_NEAR(hold->t_s, t_rest, 2.0 * kTick_s) << "goto hands over to hold when its reference is at rest";
  ASSERT_GT(t_settled, 6.0) << "never settled within 1 cm and 1 deg of the target";
  // Measured (nmpc-ekf, default disturbances, the config's seed), LateralForceRate100: the
  // go-to's reference lasts 1.73 s (at rest at t = 7.73 s); the vehicle stays inside 1 cm / 1°
  // from t = 7.83 s on, 0.10 s after the reference's end (1.83 s after the command).
  // Bound use over the run: force 0.73, torque 0.63, force rate 1.00 (the NMPC at its bound,
  // also tick to tick), torque rate 0.81.
  // ConfiguredBounds: a 1.45 s plan; the vehicle diverges at t ≈ 7 s and hits the ground
  // (the wrench then jumps by 7× the rate bounds from one tick to the next).
  const double settle_s = t_settled - t_rest;
  std::printf("goto reference %.3f s; settled (1 cm, 1 deg) %.3f s after its end (t = %.3f s)\n", t_rest - 6.0,
              settle_s, t_settled);
  EXPECT_LE(settle_s, 0.5);
}
INSTANTIATE_TEST_SUITE_P(PlanBounds, MissionGoto, ::testing::ValuesIn(kPlanBounds), bounds_name);

// A mission may fly several times: the second take-off (after a touchdown) flies like the
// first. Each flight's climb and hold: within 2 cm and 2° of its reference, no failsafe.
// Measured: first flight 1.4 cm / 1.3°; second 3.4 cm / 1.6° (the servos, see below; before
// NmpcController::reset forgot the last output: 4.7 m / 180°, a crash).
TEST(Mission, ASecondFlightAfterATouchdownFliesLikeTheFirst) {
  const std::string dir = test_dir();
  const std::string mission =
      write_file(dir, "twice.mission", "0 arm\n1 takeoff 0.5\n5 land\n10 arm\n11 takeoff 0.5\n");
  SimOptions o = mission_options(mission);
  o.duration_s = 16.0;
  const SimRun run = run_simulation(root(), o);
  for (const auto& e : commands(run)) expect_accepted(e);
  EXPECT_EQ(run.status.alloc.flight, 2u);
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kHold);
  EXPECT_EQ(run.status.alloc.reason, flight::FailsafeReason::kNone);
  const MissionEvent* td = nullptr;
  for (const auto& e : run.events)
    if (!e.is_command && e.cause == ModeCause::kTouchdown) td = &e;
  ASSERT_NE(td, nullptr);
  EXPECT_LT(td->t_s, 10.0);
  double err[2] = {0.0, 0.0}, att[2] = {0.0, 0.0};
  for (const auto& s : run.log.samples()) {
    if (s.mode != static_cast<std::uint8_t>(Mode::kTakeoff) && s.mode != static_cast<std::uint8_t>(Mode::kHold)) continue;
    const int f = s.t_s < 10.0 ? 0 : 1;
    err[f] = std::max(err[f], (s.p_W_m - s.p_ref_W_m).norm());
    for (int k = 0; k < 3; ++k)
      att[f] = std::max(att[f], std::abs(wrap_pi(s.euler_rad(k) - s.euler_ref_rad(k))) * 180.0 / M_PI);
  }
  std::printf("max error first flight %.4f m %.3f deg, second %.4f m %.3f deg\n", err[0], att[0], err[1], att[1]);
  // Each take-off starts with the servos near their hover angles (the first row of a flight):
  // after the first touchdown they were left at ±2.5 rad (the allocation swings the tilts as
  // the thrust goes to zero in ground contact), and at 3 rad/s they need ~1 s to come back,
  // during which the vehicle stays on the ground behind its climbing reference.
  const auto& rows = run.log.samples();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0 && rows[i].t_s - rows[i - 1].t_s < 1.5 * kTick_s) continue;
    double tilt = 0.0;
    for (double a : rows[i].tilt_rad) tilt = std::max(tilt, std::abs(a));
    EXPECT_LT(tilt, 0.3) << "servo angle at the take-off at t = " << rows[i].t_s << " s";
  }
  for (int f = 0; f < 2; ++f) {
    EXPECT_LT(err[f], 0.02) << "flight " << f + 1;
    EXPECT_LT(att[f], 2.0) << "flight " << f + 1;
  }
}

// ---------------------------------------------------------------------------------------------
// A trajectory replaced mid-flight leaves no jump in the reference position, velocity or
// feed-forward wrench.

class MissionSwitch : public ::testing::TestWithParam<PlanBounds> {};

TEST_P(MissionSwitch, ReplacingTheTrackedTrajectoryMidFlightIsContinuousAndFlown) {
  const std::string dir = test_dir();
  export_figure8(dir);
  // B: another figure (a slower, larger ellipse with its own attitude motion), starting at
  // the hover point like every exported scenario.
  HarmonicReferenceParams hp;
  hp.ramp_s = 2.0;
  hp.position_m[0] = {0.0, 1.5, 12.0};
  hp.position_m[1] = {0.0, 1.0, 8.0};
  hp.position_m[2] = {1.0, 0.0, 10.0};
  hp.euler_rad[0] = {0.0, -0.4, 12.0};
  hp.euler_rad[1] = {0.0, 0.1, 6.0};
  hp.euler_rad[2] = {0.0, -0.15, 6.0};
  trajectory::ExportOptions eo;
  eo.duration_s = 20.0;
  trajectory::export_trajectory_file(HarmonicReference(hp), eo, dir + "/ellipse.csv");
  // A starts at 6 s (after its ramp, from 9 s, at full speed); B replaces it at 13 s.
  const double t_switch = 13.0;
  const std::string mission =
      write_file(dir, "switch.mission", "0 arm\n1 takeoff 1.0\n6 track fig8.csv\n13 track ellipse.csv\n");
  SimOptions o = mission_options(mission);
  o.duration_s = 16.0;
  const SimRun run = run_simulation(root_with(GetParam()), o);
  const std::vector<MissionEvent> c = commands(run);
  ASSERT_EQ(c.size(), 4u);
  for (const auto& e : c) expect_accepted(e);
  EXPECT_NEAR(c[3].t_s, t_switch, 1e-9);

  const auto& r = run.log.samples();
  std::size_t i_sw = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::abs(r[i].t_s - t_switch) < 1e-9) i_sw = i;
  ASSERT_GT(i_sw, 200u);
  ASSERT_LT(i_sw + 200, r.size());
  // A is moving at the switch (else the test would prove nothing).
  EXPECT_GT(r[i_sw - 1].v_ref_W_m_s.norm(), 0.2);
  EXPECT_GT(r[i_sw - 1].w_ref_B_rad_s.norm(), 0.1);
  // And B's reference goes elsewhere: 2 s later the reference is far from where A would be.
  // The criterion: each per-tick change across the switch (rows i_sw−1 → i_sw, where the new
  // reference is first evaluated, and the two ticks after, where the finite differences see
  // it) is at most 1.5× the largest per-tick change over the 0.5 s before and the 0.5 s after
  // them (a jump is an outlier among its neighbours; a smooth reference changes alike from
  // one tick to the next). Floors: 1e-9 (m, m/s, m/s², rad/s, rad/s²) for the at-rest axes.
  RefSteps sw, near;
  for (std::size_t i = i_sw; i <= i_sw + 2; ++i) {
    const RefSteps d = ref_step(r, i);
    sw.p = std::max(sw.p, d.p);
    sw.v = std::max(sw.v, d.v);
    sw.a = std::max(sw.a, d.a);
    sw.w = std::max(sw.w, d.w);
    sw.wdot = std::max(sw.wdot, d.wdot);
    sw.att = std::max(sw.att, d.att);
  }
  const std::size_t half = static_cast<std::size_t>(0.5 / kTick_s);
  for (std::size_t i = i_sw - half; i <= i_sw + 2 + half; ++i) {
    if (i >= i_sw && i <= i_sw + 2) continue;
    const RefSteps d = ref_step(r, i);
    near.p = std::max(near.p, d.p);
    near.v = std::max(near.v, d.v);
    near.a = std::max(near.a, d.a);
    near.w = std::max(near.w, d.w);
    near.wdot = std::max(near.wdot, d.wdot);
    near.att = std::max(near.att, d.att);
  }
  std::printf("per-tick change at the switch / max nearby: p %.3g/%.3g v %.3g/%.3g a %.3g/%.3g att %.3g/%.3g "
              "w %.3g/%.3g wdot %.3g/%.3g\n",
              sw.p, near.p, sw.v, near.v, sw.a, near.a, sw.att, near.att, sw.w, near.w, sw.wdot, near.wdot);
  EXPECT_LE(sw.p, 1.5 * near.p + 1e-9);
  EXPECT_LE(sw.v, 1.5 * near.v + 1e-9);
  EXPECT_LE(sw.a, 1.5 * near.a + 1e-9);
  EXPECT_LE(sw.att, 1.5 * near.att + 1e-9);
  EXPECT_LE(sw.w, 1.5 * near.w + 1e-9);
  EXPECT_LE(sw.wdot, 1.5 * near.wdot + 1e-9);
  // The commanded wrench likewise: its change at the switch within 1.5× its changes nearby.
  auto dw = [&](std::size_t i) { return (r[i].wrench_cmd - r[i - 1].wrench_cmd).norm(); };
  double w_sw = 0.0, w_near = 0.0;
  for (std::size_t i = i_sw; i <= i_sw + 2; ++i) w_sw = std::max(w_sw, dw(i));
  for (std::size_t i = i_sw - half; i <= i_sw + 2 + half; ++i)
    if (i < i_sw || i > i_sw + 2) w_near = std::max(w_near, dw(i));
  EXPECT_LE(w_sw, 1.5 * w_near + 1e-9) << "wrench step at the switch " << w_sw << " N, nearby " << w_near;

  // And B is flown: still tracking at the end, no failsafe, within 3 cm / 3° of the reference
  // from the switch on (the blend included). ConfiguredBounds: the 1 s blend diverges (the
  // nmpc failsafe at 15.9 s, the vehicle on the ground; see PlanBounds).
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kTrack);
  EXPECT_EQ(run.status.alloc.reason, flight::FailsafeReason::kNone);
  double p_max = 0.0, att_max_deg = 0.0;
  for (std::size_t i = i_sw; i < r.size(); ++i) {
    p_max = std::max(p_max, (r[i].p_W_m - r[i].p_ref_W_m).norm());
    for (int k = 0; k < 3; ++k)
      att_max_deg = std::max(att_max_deg, std::abs(wrap_pi(r[i].euler_rad(k) - r[i].euler_ref_rad(k))) * 180.0 / M_PI);
  }
  std::printf("after the switch: max position error %.4f m, max attitude error %.3f deg\n", p_max, att_max_deg);
  EXPECT_LT(p_max, 0.03);
  EXPECT_LT(att_max_deg, 3.0);
}
INSTANTIATE_TEST_SUITE_P(PlanBounds, MissionSwitch, ::testing::ValuesIn(kPlanBounds), bounds_name);

// ---------------------------------------------------------------------------------------------
// The operator's hold and land from each flying mode: accepted at the command's tick, the
// reference continuous there (the criterion of the switch test above), and the flight ends
// as the mode says: hold at rest on a fixed pose, tracked within 2 cm / 1°; land in a
// touchdown on the ground.
struct TransitionCase {
  const char* name;
  const char* tail;   // after "0 arm / 1 takeoff 1.0"
  double t_cmd;       // the hold / land command's time
  Mode from, to;      // the mode before it, the mode it gives
};
void PrintTo(const TransitionCase& c, std::ostream* os) { *os << c.name; }

class MissionTransition : public ::testing::TestWithParam<TransitionCase> {};

TEST_P(MissionTransition, HoldAndLandFromAFlyingModeAreContinuousAndEndAsTheModeSays) {
  const TransitionCase& k = GetParam();
  const std::string dir = test_dir();
  export_figure8(dir);
  const std::string mission = write_file(dir, "t.mission", std::string("0 arm\n1 takeoff 1.0\n") + k.tail);
  SimOptions o = mission_options(mission);
  o.duration_s = k.t_cmd + 10.0;
  const config::YamlNode cfg = root();
  const SimRun run = run_simulation(cfg, o);
  const std::vector<MissionEvent> c = commands(run);
  ASSERT_FALSE(c.empty());
  for (const auto& e : c) expect_accepted(e);
  EXPECT_NEAR(c.back().t_s, k.t_cmd, 1e-9);
  Mode before = Mode::kDisarmed;
  const MissionEvent* change = nullptr;
  for (const auto& e : run.events) {
    if (e.is_command) continue;
    if (e.t_s < k.t_cmd - 1e-9) before = e.mode;
    else if (change == nullptr) change = &e;
  }
  EXPECT_EQ(before, k.from);
  ASSERT_NE(change, nullptr);
  EXPECT_EQ(change->mode, k.to);
  EXPECT_NEAR(change->t_s, k.t_cmd, 1e-9);
  EXPECT_EQ(run.status.alloc.reason, flight::FailsafeReason::kNone);

  const auto& r = run.log.samples();
  std::size_t i_sw = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::abs(r[i].t_s - k.t_cmd) < 1e-9) i_sw = i;
  ASSERT_GT(i_sw, 100u);
  ASSERT_LT(i_sw + 100, r.size());
  RefSteps sw, near;
  auto keep_max = [](RefSteps& m, const RefSteps& d) {
    m.p = std::max(m.p, d.p);
    m.v = std::max(m.v, d.v);
    m.a = std::max(m.a, d.a);
    m.w = std::max(m.w, d.w);
    m.wdot = std::max(m.wdot, d.wdot);
    m.att = std::max(m.att, d.att);
  };
  const std::size_t half = static_cast<std::size_t>(0.5 / kTick_s);
  for (std::size_t i = i_sw - half; i <= i_sw + 2 + half; ++i) keep_max(i >= i_sw && i <= i_sw + 2 ? sw : near, ref_step(r, i));
  EXPECT_LE(sw.p, 1.5 * near.p + 1e-9);
  EXPECT_LE(sw.v, 1.5 * near.v + 1e-9);
  EXPECT_LE(sw.a, 1.5 * near.a + 1e-9);
  EXPECT_LE(sw.att, 1.5 * near.att + 1e-9);
  EXPECT_LE(sw.w, 1.5 * near.w + 1e-9);
  EXPECT_LE(sw.wdot, 1.5 * near.wdot + 1e-9);

  if (k.to == Mode::kHold) {
    // Over the last 2 s: the reference a fixed pose at rest, the vehicle on it.
    EXPECT_EQ(run.status.alloc.flight_mode, Mode::kHold);
    const auto& last = r.back();
    EXPECT_NEAR(last.t_s, k.t_cmd + 10.0, 1e-9);
    for (std::size_t i = r.size() - static_cast<std::size_t>(2.0 / kTick_s); i < r.size(); ++i) {
      ASSERT_LT((r[i].p_ref_W_m - last.p_ref_W_m).norm(), 1e-9) << r[i].t_s;
      ASSERT_LT(r[i].v_ref_W_m_s.norm(), 1e-9) << r[i].t_s;
      ASSERT_LT(r[i].w_ref_B_rad_s.norm(), 1e-9) << r[i].t_s;
      ASSERT_LT((r[i].p_W_m - r[i].p_ref_W_m).norm(), 0.02) << r[i].t_s;
      for (int a = 0; a < 3; ++a)
        ASSERT_LT(std::abs(wrap_pi(r[i].euler_rad(a) - r[i].euler_ref_rad(a))), M_PI / 180.0) << r[i].t_s;
    }
    EXPECT_GT(last.p_W_m.z(), 0.05) << "airborne";
  } else {
    const sim::PlantParams pp = config::parse_sim(cfg, config::parse_vehicle(cfg), true);
    const std::vector<MissionEvent> m = mode_changes(run);
    EXPECT_EQ(m.back().mode, Mode::kDisarmed);
    EXPECT_EQ(m.back().cause, ModeCause::kTouchdown);
    EXPECT_NEAR(r.back().p_W_m.z(), pp.ground.z_m, 1e-9);
    EXPECT_EQ(run.status.alloc.source, flight::ControlSource::kZero);
  }
}

INSTANTIATE_TEST_SUITE_P(
    FlyingModes, MissionTransition,
    ::testing::Values(TransitionCase{"HoldFromTakeoff", "2 hold\n", 2.0, Mode::kTakeoff, Mode::kHold},
                      TransitionCase{"HoldFromGoto", "6 goto 0.2 0.1 1.1\n6.5 hold\n", 6.5, Mode::kGoto, Mode::kHold},
                      TransitionCase{"HoldFromTrack", "6 track fig8.csv\n12 hold\n", 12.0, Mode::kTrack, Mode::kHold},
                      TransitionCase{"HoldFromLand", "6 land\n7 hold\n", 7.0, Mode::kLand, Mode::kHold},
                      TransitionCase{"LandFromTakeoff", "2.5 land\n", 2.5, Mode::kTakeoff, Mode::kLand},
                      TransitionCase{"LandFromTrack", "6 track fig8.csv\n12 land\n", 12.0, Mode::kTrack, Mode::kLand}),
    [](const ::testing::TestParamInfo<TransitionCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace omav::simrun::missiontest
