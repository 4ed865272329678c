// omav_sim --mission in lock-step (issue 12 item 5 and its "done when"), the commands: every
// refusal with its reason, kill from every mode, the pre-arm check, a mission's trajectory
// files checked at load, and the program's outputs (events.csv, log.csv's mode column, exit
// codes). Timed operator commands go through the flight step's mode machine, from the ground
// (sim.ground), as
// app/omav_sim/sim_runner.hpp plays them. Each test writes its mission and trajectory files
// into a folder of its own under the build tree and reads what happened from SimRun: the
// events (each command's reply, each mode change) and the log (one row per allocation tick
// while flying, in mission time, with the flight::Mode in `mode`). Helpers:
// tests/app/omav_sim/mission_support.hpp.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/ops/mission_file.hpp"
#include "app/trajectory/trajectory_file.hpp"
#include "tests/app/omav_sim/mission_support.hpp"

namespace omav::simrun::missiontest {
namespace {

// ---------------------------------------------------------------------------------------------
// Every refusal through a mission: the reply names the reason (ops::reply_text) and the
// mode is unchanged.

// "refused: REASON: ..." with REASON the stable name (docs/operator-protocol.md).
TEST(Mission, CommandsInvalidInTheModeAreRefusedWithTheirReason) {
  const std::string dir = test_dir();
  export_figure8(dir);
  const std::string mission = write_file(dir, "refusals.mission",
                                         "0 takeoff\n"          // 1  before arm
                                         "0 land\n"             // 2  on the ground, disarmed
                                         "0 goto 1 0 1\n"       // 3
                                         "0 track fig8.csv\n"   // 4
                                         "0 hold\n"             // 5
                                         "0 disarm\n"           // 6  already disarmed
                                         "0.5 arm\n"            // 7  accepted
                                         "0.5 arm\n"            // 8  twice
                                         "0.5 land\n"           // 9  on the ground, armed
                                         "0.5 goto 1 0 1\n"     // 10
                                         "0.5 track fig8.csv\n" // 11
                                         "0.5 hold\n"           // 12
                                         "1 takeoff 10.5\n"     // 13 above flight.takeoff.max_height_m 10
                                         "1 takeoff 1.0\n"      // 14 accepted
                                         "6 disarm\n"           // 15 in flight (hold)
                                         "6 arm\n"              // 16 in flight
                                         "6 takeoff 1.0\n"      // 17 already flying
                                         "6.5 land\n"           // 18 accepted
                                         "7 land\n"             // 19 already landing
                                         "7 disarm\n");         // 20 in flight (land)
  SimOptions o = mission_options(mission);
  o.duration_s = 7.5;
  const SimRun run = run_simulation(root(), o);
  const std::vector<MissionEvent> c = commands(run);
  ASSERT_EQ(c.size(), 20u);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_EQ(c[i].line, static_cast<int>(i + 1));
  expect_refused(c[0], "invalid_in_mode", "arm first");
  for (int i : {1, 2, 3, 4}) expect_refused(c[static_cast<std::size_t>(i)], "invalid_in_mode", "mode disarmed");
  expect_refused(c[5], "invalid_in_mode", "already disarmed");
  expect_accepted(c[6]);
  expect_refused(c[7], "invalid_in_mode", "already armed");
  for (int i : {8, 9, 10, 11}) expect_refused(c[static_cast<std::size_t>(i)], "invalid_in_mode", "take off first");
  expect_refused(c[12], "bad_argument", "flight.takeoff.max_height_m");
  expect_accepted(c[13]);
  expect_refused(c[14], "invalid_in_mode", "mode hold");
  expect_refused(c[15], "invalid_in_mode", "already armed");
  expect_refused(c[16], "invalid_in_mode", "already flying");
  expect_accepted(c[17]);
  expect_refused(c[18], "invalid_in_mode", "already landing");
  expect_refused(c[19], "invalid_in_mode", "mode land");
  // No refused command changed the mode: armed, takeoff, hold, land, each at an accepted
  // command or the top of the climb.
  const std::vector<MissionEvent> m = mode_changes(run);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].mode, Mode::kArmed);
  EXPECT_NEAR(m[0].t_s, c[6].t_s, 1e-9);
  EXPECT_EQ(m[1].mode, Mode::kTakeoff);
  EXPECT_NEAR(m[1].t_s, c[13].t_s, 1e-9);
  EXPECT_EQ(m[2].mode, Mode::kHold);
  EXPECT_EQ(m[3].mode, Mode::kLand);
  EXPECT_NEAR(m[3].t_s, c[17].t_s, 1e-9);
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kLand);
  EXPECT_EQ(run.status.alloc.commands_accepted, 3u);
  EXPECT_EQ(run.status.alloc.commands_refused, 17u);
  // Commands of equal time go one per tick, in file order.
  EXPECT_NEAR(c[4].t_s - c[0].t_s, 4 * kTick_s, 1e-9);
}

TEST(Mission, AGotoBeyondWhatTheLongestPlanAllowsIsRefusedAsInfeasible) {
  // With flight.reference.max_duration_s = 2 s, 20 m needs a peak acceleration the bounds ×
  // margin do not allow (a rest-to-rest move of d in T needs ~ 5.8 d / T² = 29 m/s²); with
  // the default 20 s the same command is accepted (so it is the duration search that refuses).
  const std::string dir = test_dir();
  const std::string mission = write_file(dir, "far.mission", "0 arm\n1 takeoff 1.0\n6 goto 20 0 1\n");
  for (const bool short_plans : {true, false}) {
    config::YamlNode cfg = root();
    if (short_plans) cfg.set_override("flight.reference.max_duration_s=2.0");
    SimOptions o = mission_options(mission);
    o.duration_s = 6.5;
    const SimRun run = run_simulation(cfg, o);
    const std::vector<MissionEvent> c = commands(run);
    ASSERT_EQ(c.size(), 3u);
    expect_accepted(c[0]);
    expect_accepted(c[1]);
    if (short_plans) {
      expect_refused(c[2], "infeasible", "goto");
      EXPECT_EQ(run.status.alloc.flight_mode, Mode::kHold);
    } else {
      expect_accepted(c[2]);
      EXPECT_EQ(run.status.alloc.flight_mode, Mode::kGoto);
    }
  }
}

// kill from every mode: accepted, disarmed at its tick, zero rotor commands from that tick on
// (the run ends at the kill's tick: the last status is that tick's; the log, which has rows
// only while flying, ends the tick before).
struct KillCase {
  const char* name;
  Mode before;
  const char* mission;  // ends with the kill at t_kill
  double t_kill;
};

void PrintTo(const KillCase& k, std::ostream* os) { *os << k.name; }

class MissionKill : public ::testing::TestWithParam<KillCase> {};

TEST_P(MissionKill, KillIsAcceptedAndZeroesTheRotorsAtOnce) {
  const KillCase& k = GetParam();
  const std::string dir = test_dir();
  export_figure8(dir);
  const std::string mission = write_file(dir, "kill.mission", k.mission);
  SimOptions o = mission_options(mission);
  o.duration_s = k.t_kill;
  const SimRun run = run_simulation(root(), o);
  const std::vector<MissionEvent> c = commands(run);
  ASSERT_FALSE(c.empty());
  for (const auto& e : c) expect_accepted(e);
  const MissionEvent& kill = c.back();
  ASSERT_EQ(kill.command.verb, OperatorVerb::kKill);
  EXPECT_NEAR(kill.t_s, k.t_kill, 1e-9);
  // The mode just before the kill.
  Mode before = Mode::kDisarmed;
  for (const auto& e : mode_changes(run))
    if (e.t_s < k.t_kill - 1e-9) before = e.mode;
  EXPECT_EQ(before, k.before);
  const std::vector<MissionEvent> m = mode_changes(run);
  if (k.before != Mode::kDisarmed) {
    ASSERT_FALSE(m.empty());
    EXPECT_EQ(m.back().mode, Mode::kDisarmed);
    EXPECT_EQ(m.back().cause, ModeCause::kKill);
    EXPECT_NEAR(m.back().t_s, k.t_kill, 1e-9);
  } else {
    EXPECT_TRUE(m.empty());
  }
  // The kill's own tick output zero commands (AllocationTask: rotors 0, not armed).
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(run.status.alloc.source, flight::ControlSource::kZero);
  EXPECT_FALSE(run.status.alloc.flying);
  if (k.before != Mode::kDisarmed && k.before != Mode::kArmed) {
    ASSERT_FALSE(run.log.samples().empty());
    const auto& last = run.log.samples().back();
    EXPECT_NEAR(last.t_s, k.t_kill - kTick_s, 1e-9) << "flying ended at the kill's tick";
    EXPECT_EQ(last.mode, static_cast<std::uint8_t>(k.before));
    double w = 0.0;
    for (double x : last.rotor_speed_rad_s) w = std::max(w, x);
    EXPECT_GT(w, 100.0) << "the rotors were running the tick before";
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryMode, MissionKill,
    ::testing::Values(KillCase{"disarmed", Mode::kDisarmed, "0.5 kill\n", 0.5},
                      KillCase{"armed", Mode::kArmed, "0 arm\n0.5 kill\n", 0.5},
                      KillCase{"takeoff", Mode::kTakeoff, "0 arm\n1 takeoff 1.0\n2 kill\n", 2.0},
                      KillCase{"hold", Mode::kHold, "0 arm\n1 takeoff 1.0\n6 kill\n", 6.0},
                      KillCase{"goto", Mode::kGoto, "0 arm\n1 takeoff 1.0\n6 goto 1 0 1\n6.5 kill\n", 6.5},
                      KillCase{"track", Mode::kTrack, "0 arm\n1 takeoff 1.0\n6 track fig8.csv\n8 kill\n", 8.0},
                      KillCase{"land", Mode::kLand, "0 arm\n1 takeoff 1.0\n6 land\n7 kill\n", 7.0}),
    [](const ::testing::TestParamInfo<KillCase>& i) { return std::string(i.param.name); });

// The pre-arm check through a mission: right after a kill the vehicle is falling, so `arm`
// is refused with prearm_failed naming not_at_rest; once it lies on the ground it arms and
// flies a second flight (the log continues in mission time).
TEST(Mission, ArmWhileFallingAfterAKillFailsThePrearmCheckAndOnTheGroundFliesAgain) {
  const std::string dir = test_dir();
  const std::string mission =
      write_file(dir, "again.mission", "0 arm\n1 takeoff 1.0\n6 kill\n6.2 arm\n8 arm\n9 takeoff 0.5\n");
  SimOptions o = mission_options(mission);
  o.duration_s = 13.0;
  const SimRun run = run_simulation(root(), o);
  const std::vector<MissionEvent> c = commands(run);
  ASSERT_EQ(c.size(), 6u);
  for (std::size_t i : {0u, 1u, 2u, 4u, 5u}) expect_accepted(c[i]);
  // 0.2 s after the kill from 1 m: falling at about g · 0.2 s ≈ 2 m/s (> prearm.max_speed_m_s 0.1).
  expect_refused(c[3], "prearm_failed", "not_at_rest");
  EXPECT_EQ(c[3].reply.prearm_failures, static_cast<std::uint32_t>(flight::kPrearmNotAtRest));
  EXPECT_EQ(run.status.alloc.flight, 2u);
  EXPECT_EQ(run.status.alloc.flight_mode, Mode::kHold);
  // Two flights in the log: rows up to the kill, then from the second take-off on.
  const auto& r = run.log.samples();
  std::size_t gaps = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    if (r[i].t_s - r[i - 1].t_s > 1.5 * kTick_s) {
      ++gaps;
      EXPECT_NEAR(r[i - 1].t_s, 6.0 - kTick_s, 1e-9);
      EXPECT_NEAR(r[i].t_s, 9.0 + kTick_s, 1e-9);
    }
  EXPECT_EQ(gaps, 1u);
  EXPECT_NEAR(r.back().p_W_m.z(), 0.5, 0.01);
}

// ---------------------------------------------------------------------------------------------
// A mission's trajectory files are loaded and checked before the run: a malformed or
// infeasible file fails with the file's own error (file:line: reason), a missing one with the
// mission's (mission:line), and nothing flies (the timed loop never starts).

void expect_fails_before_flight(const std::string& mission, const std::string& expected_prefix,
                                const std::string& expected_reason, bool trajectory_error) {
  HeapCtx hook;
  try {
    run_simulation(root(), mission_options(mission), heap_hook, &hook);
    ADD_FAILURE() << mission << " was flown";
  } catch (const trajectory::TrajectoryFileError& e) {
    EXPECT_TRUE(trajectory_error) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(expected_prefix, 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected_reason), std::string::npos) << e.what();
  } catch (const ops::MissionError& e) {
    EXPECT_FALSE(trajectory_error) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(expected_prefix, 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected_reason), std::string::npos) << e.what();
  }
  EXPECT_EQ(hook.begins, 0) << "the run started";
}

TEST(Mission, AMalformedTrackFileFailsAtLoadWithTheFilesError) {
  const std::string dir = test_dir();
  // Line 3 has a non-number.
  const std::string bad = write_file(dir, "bad.csv",
                                     "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n"
                                     "0,0,0,1,1,0,0,0\n"
                                     "0.1,0,zero,1,1,0,0,0\n"
                                     "0.2,0,0,1,1,0,0,0\n");
  const std::string mission = write_file(dir, "m.mission", "0 arm\n1 takeoff 1.0\n6 track bad.csv\n");
  expect_fails_before_flight(mission, bad + ":3: ", "'zero' is not a number", true);
}

TEST(Mission, AnInfeasibleTrackFileFailsAtLoadWithWhereAndByHowMuch) {
  const std::string dir = test_dir();
  // x = 1.5 sin(2π t / 1 s): |a| up to 1.5 (2π)² = 59 m/s², m a ≈ 266 N, beyond any force bound.
  std::string text = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.01 * i;
    char row[128];
    std::snprintf(row, sizeof row, "%.2f,%.9f,0,1,1,0,0,0\n", t, 1.5 * std::sin(2.0 * M_PI * t));
    text += row;
  }
  const std::string fast = write_file(dir, "fast.csv", text);
  const std::string mission = write_file(dir, "m.mission", "0 arm\n1 takeoff 1.0\n6 track fast.csv\n");
  expect_fails_before_flight(mission, fast + ":", "dynamically infeasible", true);
  expect_fails_before_flight(mission, fast + ":", "nmpc.bounds.", true);
}

TEST(Mission, AMissingTrackFileIsRefusedAtLoadNamingTheMissionLine) {
  const std::string dir = test_dir();
  const std::string mission = write_file(dir, "m.mission", "0 arm\n1 takeoff 1.0\n\n6 track nowhere.csv\n");
  expect_fails_before_flight(mission, mission + ":4: ", "no such file", false);
}

// ---------------------------------------------------------------------------------------------
// The program: omav_sim --mission writes events.csv (each command with its reply, each mode
// change with its cause) and log.csv with the `mode` column; a bad track file is exit 2 with
// the file's error and no output.

const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";

int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = kSim + " --config " + kConfig + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int status = pclose(p);
  return WEXITSTATUS(status);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> v;
  for (std::string l; std::getline(f, l);) v.push_back(l);
  return v;
}

TEST(MissionCli, WritesEventsAndTheModeColumn) {
  const std::string dir = test_dir();
  const std::string mission = write_file(dir, "hop.mission", "0 arm\n1 takeoff 0.5\n1 arm\n6 land\n");
  std::string out;
  ASSERT_EQ(run_cli("--mission " + mission + " --out " + dir + "/out", out), 0) << out;
  const std::vector<std::string> ev = lines_of(dir + "/out/events.csv");
  ASSERT_GE(ev.size(), 10u);
  EXPECT_EQ(ev[0], "t_s,kind,text");
  EXPECT_EQ(ev[1], "0.000,command,\"line 1: arm -> accepted arm id=1: armed at idle\"");
  EXPECT_EQ(ev[2], "0.000,mode,\"armed\"");
  EXPECT_EQ(ev[3].rfind("1.000,command,\"line 2: takeoff 0.5 -> accepted takeoff id=2: climbing 0.50 m", 0), 0u) << ev[3];
  EXPECT_EQ(ev[4], "1.000,mode,\"takeoff\"");
  EXPECT_EQ(ev[5], "1.005,command,\"line 3: arm -> refused: invalid_in_mode: arm is not accepted in mode takeoff: "
                   "already armed\"");
  EXPECT_EQ(ev[6].rfind(",mode,\"hold\""), ev[6].size() - std::string(",mode,\"hold\"").size()) << ev[6];
  EXPECT_EQ(ev[7].rfind("6.000,command,\"line 4: land -> accepted land id=4", 0), 0u) << ev[7];
  EXPECT_EQ(ev[8], "6.000,mode,\"land\"");
  EXPECT_NE(ev.back().find(",mode,\"disarmed (touchdown)\""), std::string::npos) << ev.back();
  // The same lines on stdout.
  for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_NE(out.find(ev[i] + "\n"), std::string::npos) << ev[i];

  // log.csv: rows from take-off to touchdown, in mission time; `mode` takeoff → hold → land.
  const std::vector<std::string> log = lines_of(dir + "/out/log.csv");
  ASSERT_GT(log.size(), 2u);
  std::vector<std::string> header;
  {
    std::stringstream h(log[0]);
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  const auto mode_col = std::find(header.begin(), header.end(), "mode");
  ASSERT_NE(mode_col, header.end());
  const std::size_t col = static_cast<std::size_t>(mode_col - header.begin());
  std::vector<int> seq;
  double t_first = -1.0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    std::stringstream row(log[i]);
    std::string cell;
    for (std::size_t c = 0; c <= col && std::getline(row, cell, ','); ++c) {
      if (c == 0 && t_first < 0.0) t_first = std::stod(cell);
    }
    const int m = std::stoi(cell);
    if (seq.empty() || seq.back() != m) seq.push_back(m);
  }
  EXPECT_NEAR(t_first, 1.005, 1e-9);  // take-off: the tick after the takeoff command
  EXPECT_EQ(seq, (std::vector<int>{2, 3, 6}));
}

TEST(MissionCli, ABadTrackFileIsExitTwoWithTheFilesErrorAndNoOutput) {
  const std::string dir = test_dir();
  const std::string bad = write_file(dir, "bad.csv", "t_s,x_m,y_m,z_m,qw,qx,qy\n0,0,0,1,1,0,0\n");
  const std::string mission = write_file(dir, "m.mission", "0 arm\n1 takeoff 1.0\n6 track bad.csv\n");
  std::string out;
  EXPECT_EQ(run_cli("--mission " + mission + " --out " + dir + "/out", out), 2) << out;
  EXPECT_NE(out.find("omav_sim: trajectory file error: " + bad + ":1: missing required column 'qz'"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir + "/out/log.csv"));
  EXPECT_FALSE(fs::exists(dir + "/out/events.csv"));
}

}  // namespace
}  // namespace omav::simrun::missiontest
