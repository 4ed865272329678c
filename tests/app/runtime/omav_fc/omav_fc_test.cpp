// End-to-end tests of the omav_fc binary on the simulated plant in wall-clock real time:
// heap- and lock-freedom of the real-time threads after arming (with a positive control
// proving the monitors count), figure-eight tracking against omav_sim, SIGTERM disarm,
// each failsafe triggered through the HAL, and the SCHED_OTHER fallback without privileges.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/app/runtime/omav_fc/fc_process.hpp"

namespace {

using namespace omav::fc_test;

struct ProcResult {
  int exit_code{-1};
  std::string output;  // stdout + stderr
};

// fork/exec the command; optionally send a signal after signal_after_s; collect output.
ProcResult run(const std::vector<std::string>& argv, double signal_after_s = -1.0, int sig = SIGTERM,
               bool unprivileged = false) {
  const fs::path out = fs::temp_directory_path() / ("omav_fc_test_out_" + std::to_string(getpid()) + ".txt");
  const pid_t pid = spawn(argv, out, unprivileged);
  ProcResult r;
  if (pid < 0) return r;
  if (signal_after_s > 0.0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(signal_after_s));
    kill(pid, sig);
  }
  r.exit_code = wait_exit(pid);
  r.output = read_text(out);
  fs::remove(out);
  return r;
}

ProcResult fly(const fs::path& dir, double duration_s, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--scenario", "figure8",
                             "--duration", std::to_string(duration_s), "--out", dir.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return run(a);
}

double position_rmse(const json& m) {
  const json& p = m["position_rmse_m"];
  return std::sqrt(std::pow(p["x"].get<double>(), 2) + std::pow(p["y"].get<double>(), 2) +
                   std::pow(p["z"].get<double>(), 2));
}
double attitude_rmse(const json& m) {
  const json& a = m["attitude_rmse_deg"];
  return std::sqrt(std::pow(a["yaw"].get<double>(), 2) + std::pow(a["pitch"].get<double>(), 2) +
                   std::pow(a["roll"].get<double>(), 2));
}

// Tracking errors from a log.csv, skipping samples whose time `skip` rejects.
struct LogErrors {
  std::size_t n_all{0}, n_kept{0};
  double pos_rmse_m{0.0}, att_rmse_deg{0.0};
};
template <typename Skip>
LogErrors log_errors(const fs::path& csv, Skip skip) {
  const LogCsv l = read_log(csv);
  const std::size_t it = l.col("t_s");
  const std::size_t ip[3] = {l.col("x_m"), l.col("y_m"), l.col("z_m")};
  const std::size_t ir[3] = {l.col("x_ref_m"), l.col("y_ref_m"), l.col("z_ref_m")};
  const std::size_t ia[3] = {l.col("yaw_rad"), l.col("pitch_rad"), l.col("roll_rad")};
  const std::size_t iar[3] = {l.col("yaw_ref_rad"), l.col("pitch_ref_rad"), l.col("roll_ref_rad")};
  LogErrors e;
  double sp = 0.0, sa = 0.0;
  for (const auto& v : l.rows) {
    ++e.n_all;
    if (skip(v[it])) continue;
    ++e.n_kept;
    for (int k = 0; k < 3; ++k) {
      sp += std::pow(v[ip[k]] - v[ir[k]], 2);
      const double da = std::remainder(v[ia[k]] - v[iar[k]], 2.0 * M_PI) * 180.0 / M_PI;
      sa += da * da;
    }
  }
  if (e.n_kept > 0) {
    e.pos_rmse_m = std::sqrt(sp / static_cast<double>(e.n_kept));
    e.att_rmse_deg = std::sqrt(sa / static_cast<double>(e.n_kept));
  }
  return e;
}

// Positive control: the hooks in the binary do see an allocation and a lock in a monitored
// thread, so the zeros below are measurements, not a disconnected counter.
TEST(OmavFc, MonitorsCountAllocationsAndLocksOfAMonitoredThread) {
  const ProcResult r = run({kFc, "--self-test-monitors"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(r.output);
  EXPECT_TRUE(j["hooks_installed"].get<bool>());
  EXPECT_GE(j["allocations"].get<int>(), 1);
  // The probe's malloc (issue 15 item 7: a malloc in a real-time loop must not pass unseen).
  EXPECT_GE(j["c_allocations"].get<int>(), 1);
  EXPECT_GE(j["locks"].get<int>(), 1);
}

// ≥ 10 s of real-time flight: zero heap allocations and zero lock acquisitions in every
// real-time thread after arming; figure-eight tracking within 20 % of omav_sim's RMSE
// (computed from both log.csv files over the same samples, outside host freezes).
TEST(OmavFc, FliesTheFigureEightInRealTimeWithoutHeapOrLocksAndTracksLikeOmavSim) {
  const double T = 12.0;
  const fs::path d = fresh_dir("flight");
  const ProcResult r = fly(d, T);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  ASSERT_TRUE(rt["monitor"]["hooks_installed"].get<bool>());
  EXPECT_TRUE(rt["armed"].get<bool>());
  EXPECT_GE(rt["flight_s"].get<double>(), T);
  for (const char* name : {"alloc", "nmpc", "sim"}) {
    const json& th = rt["threads"][name];
    EXPECT_EQ(th["heap_allocations_after_arm"].get<std::uint64_t>(), 0u) << name;
    EXPECT_EQ(th["lock_acquisitions_after_arm"].get<std::uint64_t>(), 0u) << name;
    const double period_s = th["period_us"].get<double>() * 1e-6;
    // Every period of the flight ran (or was counted as missed).
    const auto cycles = th["cycles"].get<double>() + th["missed_periods"].get<double>();
    EXPECT_GE(cycles, 0.95 * T / period_s) << name;
  }
  EXPECT_EQ(rt["failsafe"]["nonfinite_commands_to_hal"].get<int>(), 0);
  EXPECT_EQ(rt["log_dropped"].get<int>(), 0);
  EXPECT_NE(r.output.find("| alloc cyc="), std::string::npos) << "status line with per-thread timing";
  // Issue 14 item 3: the NMPC's feedback deadline is wired (thread CPU clock, 200 µs shipped);
  // the ticks it ended are counted among the not-converged ones (runtime.json, metrics.json).
  const json& ct = rt["control_task"];
  ASSERT_TRUE(ct.contains("deadline_exits"));
  EXPECT_LE(ct["deadline_exits"].get<std::uint64_t>(), ct["not_converged"].get<std::uint64_t>());
  EXPECT_EQ(load(d / "metrics.json")["nmpc_deadline_exits"].get<std::uint64_t>(),
            ct["deadline_exits"].get<std::uint64_t>());
  EXPECT_TRUE(fs::exists(d / "log.csv"));
  EXPECT_TRUE(fs::exists(d / "health.csv"));

  const fs::path ds = fresh_dir("sim");
  const ProcResult s = run({kSim, "--config", kConfig, "--scenario", "figure8", "--controller",
                            rt["controller"].get<std::string>(), "--duration", std::to_string(T), "--out",
                            ds.string()});
  ASSERT_EQ(s.exit_code, 0) << s.output;

  // The development VM freezes a core for ~100 ms a few times a minute (issue 5); in wall-clock
  // real time the plant then flies open loop, which omav_sim's lock-step never sees, and the
  // first tick after it finds a state that old (stale-state failsafe: PD for recovery_cycles,
  // 0.5 s, then the NMPC takes back over). Those windows (every wake-up later than 20 ms, from
  // its release to 1.0 s after the wake-up: failsafe plus the hand-back) are excluded from BOTH
  // logs alike; the remaining flight must track within 20 % of omav_sim, and at least 60 % of
  // the flight must remain (else the run says nothing: fail).
  std::vector<std::pair<double, double>> freezes;
  for (const char* name : {"alloc", "nmpc", "sim"})
    for (const json& sp : rt["threads"][name]["latency_spikes"]) {
      const double t = sp["t_s"].get<double>();
      freezes.emplace_back(t, t + sp["latency_ms"].get<double>() * 1e-3 + 1.0);
    }
  const auto excluded = [&](double t) {
    for (const auto& f : freezes)
      if (t >= f.first && t <= f.second) return true;
    return false;
  };
  const LogErrors ef = log_errors(d / "log.csv", excluded);
  const LogErrors es = log_errors(ds / "log.csv", excluded);

  // Issue 11: both binaries write log.csv from the same flight step: the same columns, the
  // same time grid from take-off, and the same meaning of the wrench-rate columns (the ẇ the
  // allocation applied: zero on ticks not flown on the NMPC, within the rate bounds).
  {
    const LogCsv lf = read_log(d / "log.csv");
    const LogCsv ls = read_log(ds / "log.csv");
    EXPECT_EQ(lf.head, ls.head);
    for (const LogCsv* l : {&lf, &ls}) {
      ASSERT_GT(l->rows.size(), 100u);
      const std::size_t it = l->col("t_s"), idf = l->col("dfx_N_s"), ist = l->col("controller_status");
      // The log starts at take-off: the first allocation tick at or after flight time 0.
      EXPECT_GE(l->rows[0][it], 0.0);
      EXPECT_LT(l->rows[0][it], 0.005);
      EXPECT_NEAR(l->rows[1][it] - l->rows[0][it], 0.005, 1e-9) << "one row per allocation tick";
      std::size_t with_rate = 0;
      for (const auto& v : l->rows) {
        EXPECT_LE(std::abs(v[idf]), 200.0 + 1e-9);  // nmpc.bounds force_rate_max_B_N_s
        EXPECT_GE(v[ist], 0.0);
        if (v[idf] != 0.0) ++with_rate;
      }
      EXPECT_GT(with_rate, l->rows.size() / 2) << "NMPC flight applies ẇ on its segments";
    }
  }
  // Issue 14 item 5: a sample reaches the actuators ~1.1 ms after its stamp (allocation
  // stage 2 after the NMPC's feedback), not at the next allocation tick (+5.3 ms).
  const json& lat = rt["sample_to_actuation_us"];
  EXPECT_GE(lat["n"].get<double>(), 0.5 * T * 100.0) << "new plans reach the actuators (fewer after host freezes)";
  EXPECT_LE(lat["p50"].get<double>(), 1500.0);
  std::printf("sample-to-actuation latency p50/p99/max %.0f/%.0f/%.0f us\n", lat["p50"].get<double>(),
              lat["p99"].get<double>(), lat["max"].get<double>());
  ASSERT_GT(es.n_all, 0u);
  const double kept = static_cast<double>(es.n_kept) / static_cast<double>(es.n_all);
  EXPECT_GE(kept, 0.6) << freezes.size() << " host freezes left too little of the flight";
  EXPECT_LE(ef.pos_rmse_m, 1.2 * es.pos_rmse_m)
      << "omav_fc position RMSE " << ef.pos_rmse_m << " m vs omav_sim " << es.pos_rmse_m << " m";
  EXPECT_LE(ef.att_rmse_deg, 1.2 * es.att_rmse_deg)
      << "omav_fc attitude RMSE " << ef.att_rmse_deg << " deg vs omav_sim " << es.att_rmse_deg << " deg";
  const json mf = load(d / "metrics.json");
  const json ms = load(ds / "metrics.json");
  std::printf("outside %zu host freezes (%.0f %% of the flight kept): position RMSE fc %.4f m / sim %.4f m, "
              "attitude RMSE fc %.3f deg / sim %.3f deg\n", freezes.size(), 100.0 * kept, ef.pos_rmse_m,
              es.pos_rmse_m, ef.att_rmse_deg, es.att_rmse_deg);
  std::printf("whole flight (metrics.json): position RMSE fc %.4f m / sim %.4f m, attitude RMSE fc %.3f deg / "
              "sim %.3f deg\n", position_rmse(mf), position_rmse(ms), attitude_rmse(mf), attitude_rmse(ms));
}

// SIGTERM: orderly disarm, the last command on the HAL has every rotor at zero, exit 0.
TEST(OmavFc, SigtermDisarmsAndLeavesZeroRotorCommands) {
  const fs::path d = fresh_dir("sigterm");
  const auto t0 = std::chrono::steady_clock::now();
  const ProcResult r = run({kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--duration", "30", "--out", d.string()}, 3.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(took, 6.0);
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["shutdown_signal"].get<int>(), SIGTERM);
  EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed");
  EXPECT_FALSE(rt["last_command"]["armed"].get<bool>());
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
  EXPECT_GT(rt["failsafe"]["zero_ticks"].get<int>(), 0);
  EXPECT_NE(r.output.find("orderly disarm"), std::string::npos);
}

TEST(OmavFc, SigintDisarmsToo) {
  const fs::path d = fresh_dir("sigint");
  const ProcResult r = run({kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--duration", "30", "--out", d.string()}, 2.0, SIGINT);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["shutdown_signal"].get<int>(), SIGINT);
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
}

// The NMPC reports failure from t = 2 s: after more than nmpc_bad_cycles cycles the PD takes
// over inside the allocation thread and keeps the vehicle on the reference.
TEST(OmavFc, NmpcFailureHandsControlToPdInTheAllocationThread) {
  const fs::path d = fresh_dir("nmpc_fail");
  const ProcResult r = fly(d, 5.0, {"--fault", "nmpc-fail@2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "nmpc_unhealthy");
  // ~3 s of PD at 200 Hz (minus the K = 15 NMPC cycles of detection).
  EXPECT_GT(rt["failsafe"]["pd_ticks"].get<int>(), 500);
  // The NMPC output was never applied again after the fault (+ K = 15 cycles of detection).
  const double last_nmpc_flight_s =
      rt["failsafe"]["last_tracking_t_s"].get<double>() - rt["failsafe"]["takeoff_s"].get<double>();
  EXPECT_LT(last_nmpc_flight_s, 2.0 + 0.2);
  const json m = load(d / "metrics.json");
  EXPECT_LT(m["position_max_abs_m"]["x"].get<double>(), 0.2);
  EXPECT_LT(m["position_max_abs_m"]["z"].get<double>(), 0.2);
  expect_rt_threads_heap_and_lock_free(rt);
}

// The state input stops at t = 2 s: stale after 3 NMPC periods → failsafe holding the hover
// wrench; no state for hold_timeout_s (1 s) → disarm with zero rotor commands.
TEST(OmavFc, StaleStateEntersFailsafeThenDisarmsAfterTheHoldTimeout) {
  const fs::path d = fresh_dir("stale");
  const ProcResult r = fly(d, 8.0, {"--fault", "state-stale@2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "state_stale");
  EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed");
  // 1 s of hover hold at 200 Hz (fewer ticks if a host freeze made the loop skip periods).
  const int hold = rt["failsafe"]["hover_hold_ticks"].get<int>();
  EXPECT_GE(hold, 100);
  EXPECT_LE(hold, 205);
  // Disarmed at 2 s + 30 ms (stale) + 1 s (hold timeout), then 0.1 s of zero commands.
  EXPECT_GE(rt["flight_s"].get<double>(), 2.9);
  EXPECT_LE(rt["flight_s"].get<double>(), 3.6);
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
  expect_rt_threads_heap_and_lock_free(rt);
}

// Issue 15: one sample stamped an hour in the future (or in the far past), then silence. The
// stamp must not make the sample "fresh" for an hour: the failsafe acts as for a stale state,
// within the stale time, and disarms after the hold timeout.
TEST(OmavFc, OneForgedStampThenSilenceIsTheStaleFailsafe) {
  for (const char* fault : {"state-future@2", "state-past@2"}) {
    const fs::path d = fresh_dir(fault[6] == 'f' ? "future" : "past");
    const ProcResult r = fly(d, 8.0, {"--fault", fault});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json rt = load(d / "runtime.json");
    EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "state_stale") << fault;
    EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed") << fault;
    EXPECT_EQ(rt["state_input"][fault[6] == 'f' ? "withheld_future" : "withheld_stale"].get<int>(), 1) << fault;
    // Last NMPC tick within the stale time (30 ms, + one tick) of the last good sample at 2 s.
    const double last_nmpc =
        rt["failsafe"]["last_tracking_t_s"].get<double>() - rt["failsafe"]["takeoff_s"].get<double>();
    EXPECT_GE(last_nmpc, 2.0) << fault;
    EXPECT_LE(last_nmpc, 2.05) << fault;
    EXPECT_LE(rt["flight_s"].get<double>(), 3.6) << fault;
    EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0) << fault;
  }
}

// NaN in the state: failsafe (state invalid); no NaN ever reaches the HAL.
TEST(OmavFc, NanStateEntersFailsafeAndNoNanReachesTheHal) {
  const fs::path d = fresh_dir("nan");
  const ProcResult r = fly(d, 5.0, {"--fault", "state-nan@2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "state_invalid");
  EXPECT_EQ(rt["failsafe"]["nonfinite_commands_to_hal"].get<int>(), 0);
  // The NaN samples are withheld by the allocation thread (checked before the EKF is offered
  // them): the NMPC never sees one (its last accepted sample goes stale instead).
  EXPECT_GT(rt["state_input"]["withheld"].get<int>(), 0);
  EXPECT_EQ(rt["control_task"]["invalid_state"].get<int>(), 0);
  EXPECT_GT(rt["control_task"]["stale_state"].get<int>(), 0);
  EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed");  // after the hold timeout
  expect_rt_threads_heap_and_lock_free(rt);
}

// Largest |value| of the named log.csv columns over flight times [t0, t1].
double max_abs_in_window(const fs::path& csv, const std::vector<std::string>& cols, double t0, double t1) {
  const LogCsv l = read_log(csv);
  const std::size_t it = l.col("t_s");
  std::vector<std::size_t> idx;
  for (const auto& c : cols) idx.push_back(l.col(c));
  double mx = 0.0;
  for (const auto& v : l.rows) {
    if (v[it] < t0 || v[it] > t1) continue;
    for (std::size_t i : idx) mx = std::max(mx, std::abs(v[i]));
  }
  return mx;
}

// True if a host freeze (a wake-up spike of any thread) touched flight times [t0, t1].
bool freeze_in(const json& rt, double t0, double t1) {
  for (const char* name : {"alloc", "nmpc", "sim"})
    for (const json& sp : rt["threads"][name]["latency_spikes"]) {
      const double t = sp["t_s"].get<double>();
      if (t <= t1 && t + sp["latency_ms"].get<double>() * 1e-3 + 0.1 >= t0) return true;
    }
  return false;
}

// Two samples off by 10 m at t = 3 s (a motion-capture glitch lasting one NMPC period).
// With the EKF they are rejected by its gate and withheld: the NMPC's force rate in the
// window [3, 3.2] s stays what the figure eight needs there (clean runs: 52-58 N/s; bound
// 80). Negative control, same glitch without an observer: the NMPC takes the jumped sample as
// x0 and drives the force rate towards its bound (nmpc.force_rate_max_B_N_s, 200 N/s;
// measured 138-200 N/s, the solver stopping early in some runs; bound 120).
struct JumpRun {
  json rt;
  double max_fdot{0.0};
};
JumpRun fly_with_jump(const std::string& name, const std::string& controller) {
  JumpRun j;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a host freeze at the glitch says nothing
    const fs::path d = fresh_dir(name);
    const ProcResult r = fly(d, 4.0, {"--controller", controller, "--fault", "state-jump@3"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    j.rt = load(d / "runtime.json");
    j.max_fdot = max_abs_in_window(d / "log.csv", {"dfx_N_s", "dfy_N_s", "dfz_N_s"}, 3.0, 3.2);
    if (!freeze_in(j.rt, 2.9, 3.2)) return j;
    std::printf("host freeze at the glitch (attempt %d): flying again\n", attempt + 1);
  }
  ADD_FAILURE() << "host freezes hit the glitch window in 3 attempts";
  return j;
}

TEST(OmavFc, OutlierSamplesAreWithheldByTheEkfGateAndNeverReachTheNmpc) {
  const JumpRun j = fly_with_jump("jump_gated", "nmpc-ekf");
  EXPECT_GE(j.rt["state_input"]["withheld"].get<int>(), 2);
  EXPECT_GE(j.rt["state_input"]["observer_rejected"].get<int>(), 2);
  EXPECT_EQ(j.rt["failsafe"]["pd_ticks"].get<int>(), 0);
  EXPECT_EQ(j.rt["failsafe"]["hover_hold_ticks"].get<int>(), 0);
  EXPECT_LT(j.max_fdot, 80.0);
  expect_rt_threads_heap_and_lock_free(j.rt);
}

TEST(OmavFc, WithoutObserverTheOutlierReachesTheNmpc) {
  const JumpRun j = fly_with_jump("jump_ungated", "nmpc");
  EXPECT_EQ(j.rt["state_input"]["withheld"].get<int>(), 0);
  EXPECT_GT(j.max_fdot, 120.0);
  EXPECT_LE(j.max_fdot, 200.0 + 1e-6);  // never beyond the bound
  expect_rt_threads_heap_and_lock_free(j.rt);
}

// A frozen CPU (the sim and allocation threads held 100 ms at t = 3 s, as the dev VM's
// hypervisor does): the first tick after it sees a 100 ms old state (stale failsafe, as it
// should), the EKF resynchronises on the first sample after the gap instead of gating the
// world's jump out, no sample is withheld from the controllers, and the failsafe recovers
// to the NMPC after recovery_cycles; the vehicle keeps tracking.
TEST(OmavFc, AfterAFrozenCpuTheEkfResyncsAndTheNmpcTakesBackOver) {
  const fs::path d = fresh_dir("freeze");
  const ProcResult r = fly(d, 5.0, {"--fault", "cpu-freeze@3"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  bool froze = false;  // the fault happened: a ~100 ms wake-up spike at ~3 s of flight
  for (const json& sp : rt["threads"]["alloc"]["latency_spikes"])
    froze = froze || (std::abs(sp["t_s"].get<double>() - 3.0) < 0.05 && sp["latency_ms"].get<double>() > 90.0);
  EXPECT_TRUE(froze) << rt["threads"]["alloc"]["latency_spikes"].dump();
  EXPECT_GE(rt["state_input"]["observer_resyncs"].get<int>(), 1);
  // The one sample taken before the freeze and read after it is 100 ms old when read: withheld
  // as stale (by the clock read after the HAL read, not by the late tick's scheduled time);
  // nothing is refused by the gate (the EKF resyncs instead).
  EXPECT_LE(rt["state_input"]["withheld"].get<int>(), 1);
  EXPECT_EQ(rt["state_input"]["withheld"].get<int>(), rt["state_input"]["withheld_stale"].get<int>());
  EXPECT_EQ(rt["state_input"]["withheld_gate"].get<int>(), 0);
  EXPECT_GE(rt["failsafe"]["recoveries"].get<int>(), 1);
  EXPECT_LT(rt["failsafe"]["pd_ticks"].get<int>(), 250);  // recovery_cycles 100 (+ one relapse)
  // Tracking with the NMPC again at the end of the flight.
  const double last_nmpc_flight_s =
      rt["failsafe"]["last_tracking_t_s"].get<double>() - rt["failsafe"]["takeoff_s"].get<double>();
  EXPECT_GT(last_nmpc_flight_s, 4.9);
  const json m = load(d / "metrics.json");
  for (const char* ax : {"x", "y", "z"}) EXPECT_LT(m["position_max_abs_m"][ax].get<double>(), 0.1) << ax;
  expect_rt_threads_heap_and_lock_free(rt);
}

// The actuator output fails from t = 2 s: failsafe after 10 errors, disarm after 200.
TEST(OmavFc, ActuatorErrorsEnterFailsafeAndThenDisarm) {
  const fs::path d = fresh_dir("actuator");
  const ProcResult r = fly(d, 6.0, {"--fault", "actuator-error@2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "actuator_error");
  EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed");
  EXPECT_GE(rt["failsafe"]["output_errors"].get<int>(), 200);
  EXPECT_LT(rt["flight_s"].get<double>(), 4.5);
  expect_rt_threads_heap_and_lock_free(rt);
}

// Issue 15 item 3: the flight's memory does not depend on --duration. omav_fc is started
// with --duration 10 and 20000 (each with a fresh --out), /proc/PID/status read after 3 s
// (armed and tracking), then SIGTERM. With memory locking (the default: mlockall) VmLck,
// VmRSS and VmHWM must agree within 2 MB; with --no-rt (nothing locked, pages touched only
// when used) VmRSS, VmHWM and VmData (what is mapped, including reservations) must agree.
// Before the streaming log (a run log reserved for (duration + 5) s at 200 Hz): locked,
// VmLck 35 MB at 10 s vs 3.13 GB at 20000 s; --no-rt, VmData 28 MB vs 3.15 GB.
std::map<std::string, long> proc_status_kb(pid_t pid) {
  std::map<std::string, long> m;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    const auto c = line.find(':');
    if (c == std::string::npos || line.find(" kB") == std::string::npos) continue;
    m[line.substr(0, c)] = std::atol(line.c_str() + c + 1);
  }
  return m;
}
std::map<std::string, long> memory_after_3s(double duration_s, bool no_rt, const fs::path& dir) {
  std::vector<std::string> a{kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--duration", std::to_string(duration_s),
                             "--out", dir.string()};
  if (no_rt) a.push_back("--no-rt");
  const fs::path out = dir / "stdout.txt";
  const pid_t pid = spawn(a, out);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  auto m = proc_status_kb(pid);
  kill(pid, SIGTERM);
  m["exit"] = wait_exit(pid);
  return m;
}

TEST(OmavFc, MemoryAfterArmingDoesNotDependOnTheDuration) {
  constexpr long kTolKb = 2048;
  for (const bool no_rt : {false, true}) {
    const auto a = memory_after_3s(10, no_rt, fresh_dir(no_rt ? "mem10_nort" : "mem10"));
    const auto b = memory_after_3s(20000, no_rt, fresh_dir(no_rt ? "mem20000_nort" : "mem20000"));
    std::printf("%s: --duration 10: VmRSS %ld kB VmHWM %ld kB VmLck %ld kB VmData %ld kB; --duration 20000: "
                "VmRSS %ld kB VmHWM %ld kB VmLck %ld kB VmData %ld kB\n", no_rt ? "--no-rt" : "locked",
                a.at("VmRSS"), a.at("VmHWM"), a.at("VmLck"), a.at("VmData"), b.at("VmRSS"), b.at("VmHWM"),
                b.at("VmLck"), b.at("VmData"));
    EXPECT_EQ(a.at("exit"), 0);
    EXPECT_EQ(b.at("exit"), 0);
    std::vector<const char*> keys{"VmRSS", "VmHWM", "VmLck"};
    if (no_rt) keys.back() = "VmData";
    for (const char* k : keys) EXPECT_LE(std::abs(a.at(k) - b.at(k)), kTolKb) << k << (no_rt ? " (--no-rt)" : "");
    if (!no_rt) {
      EXPECT_GT(a.at("VmLck"), 0) << "memory locked (mlockall), so VmLck measures something";
    }
  }
}

// A normal 5 s flight: the writer streamed every row the allocation thread pushed (none
// dropped, none lost), one row per allocation tick on the 5 ms grid (a gap only where the
// loop missed periods), and the writer is not a monitored real-time thread.
TEST(OmavFc, ANormalFlightStreamsOneLogRowPerAllocationTickAndDropsNothing) {
  const fs::path d = fresh_dir("stream");
  const ProcResult r = fly(d, 5.0);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  const json& lg = rt["log"];
  EXPECT_EQ(rt["log_dropped"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(lg["rows_not_written"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(lg["write_errors"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(lg["metrics_errors"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(lg["ring_rows"].get<std::uint64_t>(), 400u);  // 2 s at 200 Hz
  EXPECT_LT(lg["ring_high_water"].get<std::uint64_t>(), 400u);
  EXPECT_EQ(lg["writer_policy"].get<std::string>(), "SCHED_OTHER");
  EXPECT_EQ(rt["threads"].size(), 3u) << "only alloc, nmpc, sim are monitored";
  const LogCsv l = read_log(d / "log.csv");
  const std::uint64_t rows = l.rows.size();
  EXPECT_EQ(rows, lg["rows_pushed"].get<std::uint64_t>());
  EXPECT_EQ(rows, lg["rows_written"].get<std::uint64_t>());
  ASSERT_GT(rows, 100u);
  const std::size_t it = l.col("t_s");
  std::uint64_t skipped = 0;
  for (std::size_t i = 1; i < rows; ++i) {
    const double dt = l.rows[i][it] - l.rows[i - 1][it];
    const double ticks = std::round(dt / 0.005);
    EXPECT_GE(ticks, 1.0) << "row " << i;
    EXPECT_NEAR(dt, 0.005 * ticks, 1e-4) << "row " << i;
    skipped += static_cast<std::uint64_t>(ticks) - 1;
  }
  EXPECT_LE(skipped, rt["threads"]["alloc"]["missed_periods"].get<std::uint64_t>());
  // Gaps are missed ticks (host freezes of ~100 ms on the dev VM), not lost rows; the last
  // rows (pushed just before the disarm) reached the file too.
  EXPECT_GT(l.rows.back()[it], 5.0 - 0.1);
  const json m = load(d / "metrics.json");
  EXPECT_EQ(m["samples"].get<std::uint64_t>(), rows);
}

// An --out that cannot be written (a path under a regular file): the log writer's failure is
// reported with the file's path, the vehicle still flies its whole duration (the writer
// never holds up the flight), and the exit code says outputs are missing (2).
TEST(OmavFc, AnUnwritableOutIsReportedAndDoesNotShortenTheFlight) {
  const fs::path d = fresh_dir("unwritable");
  { std::ofstream(d / "file") << "x"; }
  const fs::path out = d / "file" / "out";
  const auto t0 = std::chrono::steady_clock::now();
  const ProcResult r = fly(out, 3.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("armed and tracking"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cannot create " + (out / "log.csv").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rows not written"), std::string::npos) << r.output;
  EXPECT_GE(took, 3.0);
}

// Issue 15: --duration must be a finite number of seconds in (0, 1e6]; each refusal is a
// clear message and exit 2, before anything starts.
TEST(OmavFc, BadDurationsAreRefusedWithAClearMessage) {
  for (const char* d : {"inf", "nan", "0", "-1", "1e12"}) {
    const ProcResult r = run({kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--duration", d});
    EXPECT_EQ(r.exit_code, 2) << d << ": " << r.output;
    EXPECT_NE(r.output.find("--duration"), std::string::npos) << d << ": " << r.output;
    EXPECT_EQ(r.output.find("armed"), std::string::npos) << d << ": nothing may start";
  }
}

// Without privileges (uid nobody, RLIMIT_RTPRIO 0) SCHED_FIFO is refused: a clear warning,
// the threads run SCHED_OTHER, and the vehicle still flies.
TEST(OmavFc, WithoutPrivilegesWarnsAndFallsBackToSchedOther) {
  const fs::path d = fresh_dir("unprivileged");
  chmod(d.c_str(), 0777);
  chmod(d.parent_path().c_str(), 0777);
  const ProcResult r = run({kFc, "--arm", "auto", "--hal", "sim", "--config", kConfig, "--duration", "3", "--out", d.string()}, -1.0,
                    SIGTERM, true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("FALLING BACK TO SCHED_OTHER"), std::string::npos) << r.output;
  const json rt = load(d / "runtime.json");
  for (const char* name : {"alloc", "nmpc", "sim"})
    EXPECT_EQ(rt["threads"][name]["policy"].get<std::string>(), "SCHED_OTHER") << name;
  EXPECT_TRUE(rt["armed"].get<bool>());
}

}  // namespace
