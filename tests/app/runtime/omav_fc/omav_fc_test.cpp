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

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kFc = std::string(OMAV_BINARY_DIR) + "/app/omav_fc/omav_fc";
const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";
const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("omav_fc_test_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct ProcResult {
  int exit_code{-1};
  std::string output;  // stdout + stderr
};

// fork/exec the command; optionally send a signal after delay_s; collect output.
ProcResult run(const std::vector<std::string>& argv, double signal_after_s = -1.0, int sig = SIGTERM,
        bool unprivileged = false) {
  const fs::path out = fs::temp_directory_path() / ("omav_fc_test_out_" + std::to_string(getpid()) + ".txt");
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(out.c_str(), "w");
    if (!f) _exit(120);
    dup2(fileno(f), 1);
    dup2(fileno(f), 2);
    if (unprivileged) {
      rlimit rl{0, 0};
      setrlimit(RLIMIT_RTPRIO, &rl);
      if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(121);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(122);
  }
  ProcResult r;
  if (pid < 0) return r;
  if (signal_after_s > 0.0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(signal_after_s));
    kill(pid, sig);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  fs::remove(out);
  return r;
}

json load(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  json j;
  if (in.good()) in >> j;
  return j;
}

ProcResult fly(const fs::path& dir, double duration_s, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{kFc, "--hal", "sim", "--config", kConfig, "--scenario", "figure8",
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

// Positive control: the hooks in the binary do see an allocation and a lock in a monitored
// thread, so the zeros below are measurements, not a disconnected counter.
TEST(OmavFc, MonitorsCountAllocationsAndLocksOfAMonitoredThread) {
  const ProcResult r = run({kFc, "--self-test-monitors"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(r.output);
  EXPECT_TRUE(j["hooks_installed"].get<bool>());
  EXPECT_GE(j["allocations"].get<int>(), 1);
  EXPECT_GE(j["locks"].get<int>(), 1);
}

// ≥ 10 s of real-time flight: zero heap allocations and zero lock acquisitions in every
// real-time thread after arming; figure-eight tracking within 20 % of omav_sim's RMSE.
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
  EXPECT_TRUE(fs::exists(d / "log.csv"));
  EXPECT_TRUE(fs::exists(d / "health.csv"));

  const fs::path ds = fresh_dir("sim");
  const ProcResult s = run({kSim, "--config", kConfig, "--scenario", "figure8", "--controller",
                     rt["controller"].get<std::string>(), "--duration", std::to_string(T), "--out",
                     ds.string()});
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const json mf = load(d / "metrics.json");
  const json ms = load(ds / "metrics.json");
  const double pf = position_rmse(mf), ps = position_rmse(ms);
  const double af = attitude_rmse(mf), as = attitude_rmse(ms);
  EXPECT_LE(pf, 1.2 * ps) << "omav_fc position RMSE " << pf << " m vs omav_sim " << ps << " m";
  EXPECT_LE(af, 1.2 * as) << "omav_fc attitude RMSE " << af << " deg vs omav_sim " << as << " deg";
  RecordProperty("position_rmse_fc_m", std::to_string(pf));
  RecordProperty("position_rmse_sim_m", std::to_string(ps));
  std::printf("position RMSE fc %.4f m / sim %.4f m; attitude RMSE fc %.3f deg / sim %.3f deg\n", pf, ps, af, as);
}

// SIGTERM: orderly disarm, the last command on the HAL has every rotor at zero, exit 0.
TEST(OmavFc, SigtermDisarmsAndLeavesZeroRotorCommands) {
  const fs::path d = fresh_dir("sigterm");
  const auto t0 = std::chrono::steady_clock::now();
  const ProcResult r = run({kFc, "--hal", "sim", "--config", kConfig, "--duration", "30", "--out", d.string()}, 3.0);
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
  const ProcResult r = run({kFc, "--hal", "sim", "--config", kConfig, "--duration", "30", "--out", d.string()}, 2.0, SIGINT);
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
  // ~3 s of PD at 200 Hz (minus the K = 5 NMPC cycles of detection).
  EXPECT_GT(rt["failsafe"]["pd_ticks"].get<int>(), 500);
  EXPECT_EQ(rt["failsafe"]["recoveries"].get<int>(), 0);  // the NMPC never recovers here
  const json m = load(d / "metrics.json");
  EXPECT_LT(m["position_max_abs_m"]["x"].get<double>(), 0.2);
  EXPECT_LT(m["position_max_abs_m"]["z"].get<double>(), 0.2);
  EXPECT_EQ(rt["threads"]["alloc"]["heap_allocations_after_arm"].get<int>(), 0);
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
  const int hold = rt["failsafe"]["hover_hold_ticks"].get<int>();
  EXPECT_GE(hold, 190);  // 1 s at 200 Hz
  EXPECT_LE(hold, 205);
  EXPECT_LT(rt["flight_s"].get<double>(), 5.0);  // disarmed long before the 8 s
  EXPECT_EQ(rt["last_command"]["max_rotor_speed_rad_s"].get<double>(), 0.0);
}

// NaN in the state: failsafe (state invalid); no NaN ever reaches the HAL.
TEST(OmavFc, NanStateEntersFailsafeAndNoNanReachesTheHal) {
  const fs::path d = fresh_dir("nan");
  const ProcResult r = fly(d, 5.0, {"--fault", "state-nan@2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json rt = load(d / "runtime.json");
  EXPECT_EQ(rt["failsafe"]["reason"].get<std::string>(), "state_invalid");
  EXPECT_EQ(rt["failsafe"]["nonfinite_commands_to_hal"].get<int>(), 0);
  EXPECT_GT(rt["control_task"]["invalid_state"].get<int>(), 0);
  EXPECT_EQ(rt["failsafe"]["final_mode"].get<std::string>(), "disarmed");  // after the hold timeout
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
}

// Without privileges (uid nobody, RLIMIT_RTPRIO 0) SCHED_FIFO is refused: a clear warning,
// the threads run SCHED_OTHER, and the vehicle still flies.
TEST(OmavFc, WithoutPrivilegesWarnsAndFallsBackToSchedOther) {
  const fs::path d = fresh_dir("unprivileged");
  chmod(d.c_str(), 0777);
  chmod(d.parent_path().c_str(), 0777);
  const ProcResult r = run({kFc, "--hal", "sim", "--config", kConfig, "--duration", "3", "--out", d.string()}, -1.0,
                    SIGTERM, true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("FALLING BACK TO SCHED_OTHER"), std::string::npos) << r.output;
  const json rt = load(d / "runtime.json");
  for (const char* name : {"alloc", "nmpc", "sim"})
    EXPECT_EQ(rt["threads"][name]["policy"].get<std::string>(), "SCHED_OTHER") << name;
  EXPECT_TRUE(rt["armed"].get<bool>());
}

}  // namespace
