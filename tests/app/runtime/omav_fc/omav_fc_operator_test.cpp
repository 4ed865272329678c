// End-to-end tests of omav_fc's command mode (issue 12 item 4, "Done when"): omav_fc --hal sim
// without --arm auto waits on the ground for the operator; the real omav_ctl binary commands it
// over the Unix socket of a test config (operator.socket_path in a temp folder), in wall-clock
// real time: refusals, arm (after the pre-arm window), takeoff, hold, track FILE (the figure
// eight exported by omav_sim), land to touchdown; and kill in flight (zero rotor commands
// within one allocation period). Every wait polls `omav_ctl status` (omav_fc's own clock) with
// generous deadlines: a loaded 2-core VM slows the run down, it must not fail it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/app/runtime/omav_fc/fc_process.hpp"

namespace {

using namespace omav::fc_test;

struct ProcRun {
  int exit_code{-1};
  std::string out;
};

ProcRun run(const std::vector<std::string>& argv, const fs::path& dir) {
  const fs::path out = dir / ("run_" + std::to_string(getpid()) + ".txt");
  ProcRun r;
  r.exit_code = wait_exit(spawn(argv, out));
  r.out = read_text(out);
  fs::remove(out);
  return r;
}

// The shipped config with the operator socket in `dir` (nothing else changed: the flight
// modes fly with their shipped defaults).
fs::path write_config(const fs::path& dir) {
  return config_with(dir, {{"socket_path: /run/omav/omav_fc.sock", "socket_path: " + (dir / "fc.sock").string()}});
}

struct Fc {
  fs::path dir, cfg, out, log, socket;
  pid_t pid{-1};
  ProcRun ctl(const std::vector<std::string>& args) const {
    std::vector<std::string> a{kCtl, "--socket", socket.string(), "--timeout", "10"};
    a.insert(a.end(), args.begin(), args.end());
    return run(a, dir);
  }
  // "key: value" of `omav_ctl status` ("" if not answered).
  std::string status(const std::string& key, ProcRun* raw = nullptr) const {
    const ProcRun r = ctl({"status"});
    if (raw) *raw = r;
    if (r.exit_code != 0) return "";
    const auto i = r.out.find("\n" + key + ": ");
    if (i == std::string::npos) return "";
    const auto b = i + key.size() + 3;
    return r.out.substr(b, r.out.find('\n', b) - b);
  }
  // Poll status until mode == m (or the deadline in wall-clock seconds).
  bool wait_mode(const std::string& m, double deadline_s) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(deadline_s);
    while (std::chrono::steady_clock::now() < until) {
      if (status("mode") == m) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  // omav_fc's own time (status t_s), -1 if not answered.
  double t_s() const {
    const std::string v = status("t_s");
    return v.empty() ? -1.0 : std::atof(v.c_str());
  }
  // A command that a host freeze can refuse for a moment (the stale-state failsafe: "failsafe
  // active"): retried for a few seconds; any other refusal is the answer.
  ProcRun ctl_retrying(const std::vector<std::string>& args) const {
    ProcRun r;
    for (int i = 0; i < 30; ++i) {
      r = ctl(args);
      if (r.exit_code == 0 || r.out.find("failsafe active") == std::string::npos) return r;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return r;
  }
};

// omav_fc in command mode (no --arm auto), waiting until its socket answers with a flight
// status (before the flight threads run, status says "mode: unknown" and commands are
// refused as unavailable).
Fc start_fc(const std::string& name) {
  Fc f;
  f.dir = fresh_dir(name);
  f.cfg = write_config(f.dir);
  f.out = f.dir / "out";
  f.log = f.dir / "omav_fc.txt";
  f.socket = f.dir / "fc.sock";
  f.pid = spawn({kFc, "--hal", "sim", "--config", f.cfg.string(), "--out", f.out.string()}, f.log);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto up = [&] {
    const std::string m = f.status("mode");
    return !m.empty() && m != "unknown";
  };
  while (std::chrono::steady_clock::now() < until && !up())
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return f;
}

// arm, retried while the pre-arm window (1 s of samples) is not yet full or the flight threads
// do not take commands yet; any other refusal fails.
ProcRun arm(const Fc& f) {
  ProcRun r;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    r = f.ctl({"arm"});
    if (r.exit_code == 0) return r;
    const bool retry = r.out.find("refused: prearm_failed") == 0 || r.out.find("refused: unavailable") == 0;
    if (!retry) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return r;
}

int stop_fc(Fc& f) {
  kill(f.pid, SIGINT);
  const int rc = wait_exit(f.pid);
  f.pid = -1;
  return rc;
}

// flight::Mode codes (app/flight/mode_machine.hpp), as log.csv's `mode` column writes them.
constexpr int kTakeoff = 2, kHold = 3, kTrack = 5, kLand = 6;

TEST(OmavFcOperator, FliesArmTakeoffTrackLandCommandedThroughOmavCtlWithoutHeapOrLocks) {
  const fs::path exp_dir = fresh_dir("export");
  const fs::path fig8 = exp_dir / "fig8.csv";
  const ProcRun ex = run({kSim, "--config", kConfig, "--export-trajectory", fig8.string(), "--scenario", "figure8"}, exp_dir);
  ASSERT_EQ(ex.exit_code, 0) << ex.out;

  Fc f = start_fc("mission");
  ASSERT_FALSE(f.status("mode").empty()) << "omav_fc does not answer on " << f.socket << ":\n" << read_text(f.log);
  EXPECT_EQ(f.status("mode"), "disarmed");
  EXPECT_EQ(f.status("armed"), "no");

  // takeoff before arm: refused with its reason, exit 1.
  ProcRun r = f.ctl({"takeoff"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out.find("refused: invalid_in_mode: takeoff is not accepted in mode disarmed"), 0u) << r.out;

  r = arm(f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("accepted arm"), 0u) << r.out;
  // status is refreshed by omav_fc's telemetry thread every 10 ms: it follows the reply.
  EXPECT_TRUE(f.wait_mode("armed", 10.0));

  r = f.ctl({"takeoff", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("hold", 60.0)) << "no hold after the climb:\n" << read_text(f.log);
  // Hovering 1 m above the ground start (sim.ground: the origin, CoM at z 0).
  {
    std::istringstream p(f.status("position_W_m"));
    double x = 0, y = 0, z = 0;
    p >> x >> y >> z;
    EXPECT_NEAR(z, 1.0, 0.1);
    EXPECT_NEAR(x, 0.0, 0.1);
    EXPECT_NEAR(y, 0.0, 0.1);
  }

  // A bad trajectory file is refused before it reaches the flight step, with the file's own
  // error (file and line), and changes nothing.
  {
    std::string csv = read_text(fig8);
    const auto r1 = csv.find('\n', csv.find("t_s")) + 1;    // the first data row (t = 0) ...
    const auto r2 = csv.find('\n', r1) + 1;
    const auto r3 = csv.find('\n', r2) + 1;
    csv.insert(r3, csv.substr(r1, r2 - r1));                  // ... again after the second: time goes back
    const fs::path bad = exp_dir / "back.csv";
    std::ofstream(bad) << csv;
    r = f.ctl({"track", bad.string()});
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_EQ(r.out.find("refused: bad_argument: " + bad.string() + ":"), 0u) << r.out;
    EXPECT_EQ(f.status("mode"), "hold");
  }
  r = f.ctl_retrying({"track", fig8.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(f.wait_mode("track", 10.0));
  EXPECT_EQ(f.status("track_file"), fig8.string());
  // Some seconds on the figure eight, by omav_fc's clock.
  const double t_track = f.t_s();
  ASSERT_GT(t_track, 0.0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (f.t_s() < t_track + 6.0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));

  r = f.ctl_retrying({"land"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("disarmed", 90.0)) << "no touchdown:\n" << read_text(f.log);
  EXPECT_EQ(f.status("armed"), "no");
  {
    // Landed on the simulated ground at rest (the world runs on, not frozen): the pre-arm
    // checks pass again, so it can be armed (and disarmed) for a next flight.
    std::istringstream p(f.status("position_W_m"));
    double x = 0, y = 0, z = 1;
    p >> x >> y >> z;
    EXPECT_NEAR(z, 0.0, 0.02) << "sim.ground.z_m";
  }
  // A second flight from where it landed (the world runs on; flight time 0 of the second
  // take-off comes from the flight step): arm, climb, hover 1 m up, land again.
  r = arm(f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = f.ctl({"takeoff", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("hold", 60.0)) << "second flight: no hold:\n" << read_text(f.log);
  {
    std::istringstream p(f.status("position_W_m"));
    double x = 0, y = 0, z = 0;
    p >> x >> y >> z;
    EXPECT_NEAR(z, 1.0, 0.1) << "second flight hovers 1 m above the ground";
  }
  r = f.ctl_retrying({"land"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("disarmed", 90.0)) << "second flight: no touchdown:\n" << read_text(f.log);

  ASSERT_EQ(stop_fc(f), 0) << read_text(f.log);
  const json rt = load(f.out / "runtime.json");
  expect_rt_threads_heap_and_lock_free(rt);
  EXPECT_EQ(rt["arm"], "operator");
  EXPECT_EQ(rt["flight_modes"]["final_mode"], "disarmed");
  EXPECT_EQ(rt["flight_modes"]["final_cause"], "touchdown");
  int touchdowns = 0;
  for (const json& c : rt["flight_modes"]["changes_seen"])
    touchdowns += (c["from"] == "land" && c["to"] == "disarmed" && c["cause"] == "touchdown") ? 1 : 0;
  EXPECT_EQ(touchdowns, 2) << rt["flight_modes"].dump();
  EXPECT_EQ(rt["flight_modes"]["flights"].get<int>(), 2);
  EXPECT_GE(rt["flight_modes"]["commands_refused"].get<int>(), 1);  // the takeoff before arm (the bad
                                                                    // file never reached the step)
  EXPECT_GE(rt["flight_modes"]["commands_accepted"].get<int>(), 7);  // arm, takeoff, track, land, arm, takeoff, land
  EXPECT_EQ(rt["operator"]["withdrawn"].get<int>(), 0);
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
  EXPECT_EQ(rt["failsafe"]["nonfinite_commands_to_hal"].get<int>(), 0);

  // log.csv: the modes in order, takeoff → hold → track → land.
  const LogCsv l = read_log(f.out / "log.csv");
  ASSERT_GT(l.rows.size(), 400u);
  const std::size_t im = l.col("mode");
  std::vector<int> seq;
  for (const auto& v : l.rows) {
    const int m = static_cast<int>(v[im]);
    if (seq.empty() || seq.back() != m) seq.push_back(m);
  }
  const std::vector<int> want{kTakeoff, kHold, kTrack, kLand};
  std::size_t k = 0;
  for (int m : seq)
    if (k < want.size() && m == want[k]) ++k;
  std::string got;
  for (int m : seq) got += std::to_string(m) + " ";
  EXPECT_EQ(k, want.size()) << "mode sequence in log.csv: " << got;

  // Tracking while in track: position error against the reference the modes fly. Bound 5 cm
  // RMSE and 25 cm at worst: the figure eight's amplitude is 1 m; omav_fc tracks it at ~1 cm
  // (runtime-measurements.md); a ~100 ms host freeze of this VM (stale-state failsafe, PD for
  // 0.5 s) can add a transient of a few cm, a diverging or crashed flight is far beyond (1.5 m
  // in the failed runs with 0.2 s stops).
  const std::size_t ix = l.col("x_m"), iy = l.col("y_m"), iz = l.col("z_m");
  const std::size_t irx = l.col("x_ref_m"), iry = l.col("y_ref_m"), irz = l.col("z_ref_m");
  double sum2 = 0.0, worst = 0.0;
  std::size_t n = 0;
  for (const auto& v : l.rows) {
    if (static_cast<int>(v[im]) != kTrack) continue;
    const double e = std::hypot(v[ix] - v[irx], v[iy] - v[iry], v[iz] - v[irz]);
    sum2 += e * e;
    worst = std::max(worst, e);
    ++n;
  }
  ASSERT_GT(n, 5u * 200u) << "at least 5 s in track";
  const double rmse = std::sqrt(sum2 / static_cast<double>(n));
  std::printf("track: %zu rows, position error RMSE %.4f m, max %.4f m\n", n, rmse, worst);
  EXPECT_LT(rmse, 0.05);
  EXPECT_LT(worst, 0.25);
  // The figure eight was flown: the reference moved across most of its x amplitude (±1 m).
  double xmin = 1e9, xmax = -1e9;
  for (const auto& v : l.rows)
    if (static_cast<int>(v[im]) == kTrack) {
      xmin = std::min(xmin, v[irx]);
      xmax = std::max(xmax, v[irx]);
    }
  EXPECT_GT(xmax - xmin, 0.8);

  // health.csv names the flight mode.
  const std::string health = read_text(f.out / "health.csv");
  EXPECT_NE(health.find(",flight_mode,mode_cause,"), std::string::npos);
  EXPECT_NE(health.find(",track,"), std::string::npos);
  // The socket file is gone after the orderly stop.
  EXPECT_FALSE(fs::exists(f.socket));
}

TEST(OmavFcOperator, KillInFlightReachesZeroRotorCommandsWithinOneAllocationPeriodAndASecondFlightFollows) {
  Fc f = start_fc("kill");
  ASSERT_FALSE(f.status("mode").empty()) << read_text(f.log);
  ProcRun r = arm(f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = f.ctl({"takeoff", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("hold", 60.0)) << read_text(f.log);

  r = f.ctl({"kill"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("accepted kill"), 0u) << r.out;
  // The reply comes after the tick that wrote the zero command (status follows within 10 ms).
  EXPECT_TRUE(f.wait_mode("disarmed", 10.0));
  EXPECT_EQ(f.status("armed"), "no");

  // It falls onto the simulated ground and rests there; a second flight in the same run (the
  // world is not frozen; flight time 0 of the second take-off comes from the flight step):
  // arm again once at rest, climb, hover at 1 m above the new start, land.
  // "At rest" is the test's to wait for: right after the kill the vehicle is still at hover
  // speed ~0 for the first ~10 ms of its fall, where the prearm check (|v| < 0.1 m/s) would
  // accept an arm in the air (seen once in CI: the second take-off started at z 1 m, hovered
  // at 2 m). So: on the ground (z < 0.05 m) and not moving over 100 ms, at most 5 s.
  {
    auto z_now = [&] {
      std::istringstream p(f.status("position_W_m"));
      double x = 9, y = 9, z = 9;
      p >> x >> y >> z;
      return z;
    };
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    double z_prev = z_now();
    bool grounded = false;
    while (!grounded && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const double z = z_now();
      grounded = z < 0.05 && std::abs(z - z_prev) < 0.005;
      z_prev = z;
    }
    ASSERT_TRUE(grounded) << "the killed vehicle did not come to rest on the ground within 5 s (z " << z_prev << ")";
  }
  r = arm(f);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = f.ctl({"takeoff", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(f.wait_mode("hold", 60.0)) << read_text(f.log);
  {
    std::istringstream p(f.status("position_W_m"));
    double x = 9, y = 9, z = 9;
    p >> x >> y >> z;
    EXPECT_NEAR(z, 1.0, 0.1) << "second flight hovers 1 m above the ground";
    EXPECT_NEAR(x, 0.0, 0.2);
    EXPECT_NEAR(y, 0.0, 0.2);
  }
  r = f.ctl({"kill"});  // the second kill: also measured
  ASSERT_EQ(r.exit_code, 0) << r.out;

  ASSERT_EQ(stop_fc(f), 0) << read_text(f.log);
  const json rt = load(f.out / "runtime.json");
  expect_rt_threads_heap_and_lock_free(rt);
  EXPECT_EQ(rt["flight_modes"]["final_cause"], "kill");
  EXPECT_EQ(rt["last_command"]["armed"], false);
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
  const json& op = rt["operator"];
  EXPECT_EQ(op["kills_not_zero"].get<int>(), 0) << "the kill's tick wrote a non-zero rotor command";
  ASSERT_EQ(op["kill_to_zero_us"]["n"].get<int>(), 2);
  EXPECT_EQ(rt["flight_modes"]["flights"].get<int>(), 2);
  EXPECT_LE(op["kill_to_zero_us"]["max"].get<double>(),
            op["allocation_period_us"].get<double>() + rt["threads"]["alloc"]["wake_latency_us"]["max"].get<double>() +
                rt["threads"]["alloc"]["compute_us"]["max"].get<double>() + 500.0)
      << "both kills";
  // Queued → HAL write of all-zero rotor commands: the first allocation stage 2 after the
  // command was queued takes it, so at most one allocation period (5 ms) plus the delay that
  // stage itself suffered: its wake-up latency and compute time on this shared VM (both
  // measured in the same run, runtime.json threads.alloc), plus 0.5 ms for the claim and reads.
  const double kill_us = op["kill_to_zero_us"]["last"].get<double>();
  const double period_us = op["allocation_period_us"].get<double>();
  const json& alloc = rt["threads"]["alloc"];
  const double slack_us =
      alloc["wake_latency_us"]["max"].get<double>() + alloc["compute_us"]["max"].get<double>() + 500.0;
  const double queued_us = op["kill_to_zero_us"]["last_queued"].get<double>();
  const double stage_us = op["kill_to_zero_us"]["last_stage"].get<double>();
  std::printf("kill -> zero rotor commands at the HAL: %.0f us = queued %.0f us + stage %.0f us (allocation period "
              "%.0f us, stage delay bound %.0f us)\n", kill_us, queued_us, stage_us, period_us, slack_us);
  EXPECT_GT(kill_us, 0.0);
  EXPECT_LE(kill_us, period_us + slack_us);
  EXPECT_NEAR(queued_us + stage_us, kill_us, 1.0);
  // The property itself, free of VM noise: the kill is taken by the first stage-2 tick after
  // it was queued, so the release of that tick lies at most one period after the enqueue (a
  // period the loop skipped after a host freeze, counted in missed_periods, postpones it).
  const double missed = alloc["missed_periods"].get<double>();
  EXPECT_LE(queued_us, period_us * (1.0 + missed)) << missed << " missed allocation periods";
  EXPECT_LE(stage_us, slack_us);
}

}  // namespace
