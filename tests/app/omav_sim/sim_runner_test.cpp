#include "app/omav_sim/sim_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/faults/fault_plan.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";

config::YamlNode root() { return config::YamlNode::load_file(kConfig); }

TEST(SimRunner, PdTracksTheFigureEightWithoutDisturbances) {
  // Issue 2 acceptance: PD, --disturbance off: position RMSE ≤ 3 cm, attitude RMSE ≤ 2° per axis.
  SimOptions o;
  o.controller = "pd";
  o.disturbances = false;
  const SimRun run = run_simulation(root(), o);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(run.metrics.position[k].rmse, 0.03) << k;
    EXPECT_LE(run.metrics.attitude[k].rmse, 2.0) << k;
  }
  EXPECT_EQ(run.metrics.samples, 6001u);  // 30 s at 200 Hz, both ends
  EXPECT_EQ(run.log.dropped(), 0u);
}

TEST(SimRunner, PdShowsTheYawOffsetOfTheUnmodeledTorque) {
  // PD has no integral action: the 0.5 N·m yaw torque leaves a yaw offset of about
  // τ / (J_zz k_p) = 0.5 / (0.18·100) rad = 1.6° (the plant's J_zz is 10 % larger, which
  // does not change a static offset). The world force leaves a z offset Δf_z/(m k_p).
  SimOptions o;
  o.controller = "pd";
  const SimRun run = run_simulation(root(), o);
  const double yaw_offset_deg = 0.5 / (0.18 * 100.0) * 180.0 / M_PI;
  EXPECT_NEAR(run.metrics.attitude[0].median_abs, yaw_offset_deg, 0.15 * yaw_offset_deg);
  // z: Δf_z = −2 N and 5 % more mass: −(2 + 0.05·4.5·9.81) / (4.5·16) m.
  const double z_offset = (2.0 + 0.05 * 4.5 * 9.81) / (4.5 * 16.0);
  EXPECT_NEAR(run.metrics.position[2].median_abs, z_offset, 0.1 * z_offset);
}

TEST(SimRunner, SameSeedGivesTheSameRunAndAnotherSeedDoesNot) {
  SimOptions o;
  o.controller = "pd";
  o.duration_s = 3.0;
  o.seed = 5;
  const SimRun a = run_simulation(root(), o), b = run_simulation(root(), o);
  o.seed = 6;
  const SimRun c = run_simulation(root(), o);
  ASSERT_EQ(a.log.samples().size(), b.log.samples().size());
  const auto& sa = a.log.samples().back();
  const auto& sb = b.log.samples().back();
  const auto& sc = c.log.samples().back();
  EXPECT_EQ((sa.p_W_m - sb.p_W_m).norm(), 0.0);
  EXPECT_GT((sa.p_W_m - sc.p_W_m).norm(), 0.0);
}

class SimRunnerHeap : public ::testing::TestWithParam<const char*> {};

TEST_P(SimRunnerHeap, ControlAllocationAndPlantStepsDoNotAllocate) {
  // The hook brackets the timed loop: state sampling, the observer update, the control step
  // (PD or the NMPC's feedback and prepare), the allocation step, the HAL write, the plant
  // step and the log push all run inside it.
  SimOptions o;
  o.controller = GetParam();
  o.duration_s = 2.0;
  struct Ctx {
    std::size_t start{0}, count{0};
  } ctx;
  auto hook = [](bool begin, void* p) {
    auto* c = static_cast<Ctx*>(p);
    if (begin) c->start = test::heap_allocations();
    else c->count = test::heap_allocations() - c->start;
  };
  run_simulation(root(), o, hook, &ctx);
  EXPECT_EQ(ctx.count, 0u);
}
INSTANTIATE_TEST_SUITE_P(Controllers, SimRunnerHeap, ::testing::Values("pd", "nmpc", "nmpc-ekf"));

double max_lateral_force_cmd(const SimRun& r) {
  double m = 0.0;
  for (const auto& s : r.log.samples()) m = std::max({m, std::abs(s.wrench_cmd(0)), std::abs(s.wrench_cmd(1))});
  return m;
}

TEST(SimRunner, ObserverRejectsCorruptedSamplesAndTheVehicleKeepsTracking) {
  // Issue 4: a NaN sample, a 10 m position jump and a 90° attitude jump are rejected and
  // counted; the controller never sees them, so tracking matches the clean run.
  SimOptions o;
  o.controller = "nmpc-ekf";
  o.duration_s = 20.0;
  const SimRun clean = run_simulation(root(), o);
  faults::add_fault("state-nan@5:1", o.faults);
  faults::add_fault("state-jump@10:10", o.faults);
  faults::add_fault("state-attitude@15:90", o.faults);
  const SimRun faulty = run_simulation(root(), o);
  EXPECT_EQ(faulty.faults_injected, 5u);  // 1 NaN sample, 2 + 2 glitch samples
  EXPECT_GE(faulty.state_rejected, clean.state_rejected + 5);
  // A withheld sample alone is no failsafe: the controllers flew on the last good one.
  EXPECT_EQ(faulty.status.alloc.transitions, clean.status.alloc.transitions);
  EXPECT_EQ(faulty.status.alloc.pd_ticks, 0u);
  EXPECT_EQ(faulty.status.alloc.mode, flight::FlightMode::kTracking);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(faulty.metrics.position[k].rmse, 1.1 * clean.metrics.position[k].rmse + 1e-4) << k;
    EXPECT_LE(faulty.metrics.attitude[k].rmse, 1.1 * clean.metrics.attitude[k].rmse + 0.01) << k;
  }
  EXPECT_LE(max_lateral_force_cmd(faulty), max_lateral_force_cmd(clean) + 0.5);
  for (const auto& s : faulty.log.samples()) {
    ASSERT_TRUE(s.disturbance_hat.allFinite());
    ASSERT_TRUE(s.wrench_cmd.allFinite());
  }
}

TEST(SimRunner, WithoutObserverAPositionJumpReachesTheController) {
  // The negative control for the test above: PD has no gate, so the 10 m jump is its input
  // for one tick and it commands the lateral force limit (40 N). (The servos' rate limit
  // absorbs a 10 ms spike, so the position barely moves: the wrench shows the difference.)
  SimOptions o;
  o.controller = "pd";
  o.disturbances = false;
  o.duration_s = 12.0;
  const SimRun clean = run_simulation(root(), o);
  faults::add_fault("state-jump@10:10", o.faults);
  const SimRun faulty = run_simulation(root(), o);
  EXPECT_EQ(faulty.state_rejected, 0u);
  EXPECT_LT(max_lateral_force_cmd(clean), 20.0);  // gravity seen in the tilted body frame + manoeuvre
  EXPECT_NEAR(max_lateral_force_cmd(faulty), 40.0, 1e-9);
}

// Issue 15 in lock-step: one sample stamped an hour ahead (or an hour back) at t = 5 s, then
// silence: the stale failsafe within the stale time (3 NMPC periods), then hover hold for the
// hold timeout (1 s) and disarm. Without the lower age bound the forged sample would be
// "fresh" for an hour and the NMPC would fly on it.
TEST(SimRunner, OneForgedStampThenSilenceIsTheStaleFailsafe) {
  for (const char* fault : {"state-future@5", "state-past@5"}) {
    SimOptions o;
    o.controller = "nmpc-ekf";
    o.duration_s = 8.0;
    faults::add_fault(fault, o.faults);
    const SimRun run = run_simulation(root(), o);
    const flight::AllocationStatus& s = run.status.alloc;
    EXPECT_EQ(s.reason, flight::FailsafeReason::kStateStale) << fault;
    EXPECT_EQ(s.mode, flight::FlightMode::kDisarmed) << fault;
    // NMPC ticks from take-off to 5 s + 30 ms at most (one tick more for the sample at 5 s).
    EXPECT_GE(s.nmpc_ticks, 1000u) << fault;
    EXPECT_LE(s.nmpc_ticks, 1008u) << fault;
    EXPECT_EQ(s.hold_ticks, 200u) << fault;  // hold_timeout_s 1.0 at 5 ms
    EXPECT_EQ(run.faults_injected, 1u);
  }
}

// cpu-freeze in lock-step: the flight step is not run for 100 ms while the world goes on with
// the held command (as omav_fc on a frozen CPU). The first sample after it is fresh, so no
// state failsafe; the 100 ms gap makes the EKF resync instead of predicting across it, and
// the NMPC (silent for 10 cycles, within nmpc_bad_cycles 15) flies on.
TEST(SimRunner, AfterAFrozenFlightStepTheEkfResyncsAndTheNmpcFliesOn) {
  SimOptions o;
  o.controller = "nmpc-ekf";
  o.duration_s = 6.0;
  faults::add_fault("cpu-freeze@3:100", o.faults);
  const SimRun run = run_simulation(root(), o);
  const flight::AllocationStatus& s = run.status.alloc;
  EXPECT_EQ(s.observer.resyncs, 1u);
  EXPECT_EQ(s.mode, flight::FlightMode::kTracking);
  EXPECT_EQ(s.reason, flight::FailsafeReason::kNone);
  // The track tick at −5 ms, 6 s at 200 Hz from t = 0 (both ends), minus the 20 frozen ticks.
  EXPECT_EQ(s.nmpc_ticks, 1u + 1201u - 20u);
  for (int k = 0; k < 3; ++k) EXPECT_LT(run.metrics.position[k].max_abs, 0.1) << k;
}

TEST(SimRunner, FaultSpecsParseAndBadOnesAreRefused) {
  faults::FaultPlan p;
  faults::add_fault("state-attitude@15:90", p);
  EXPECT_DOUBLE_EQ(p.state_attitude_at_s, 15.0);
  EXPECT_DOUBLE_EQ(p.state_attitude_deg, 90.0);
  faults::add_fault("cpu-freeze@3:50", p);
  EXPECT_DOUBLE_EQ(p.cpu_freeze_ms, 50.0);
  EXPECT_EQ(p.count(), 2);
  auto refused = [](const std::string& spec, const std::string& expected) {
    faults::FaultPlan q;
    q.state_jump_at_s = 1.0;  // a state-jump already given
    try {
      faults::add_fault(spec, q);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << spec << ": " << e.what();
      return;
    }
    ADD_FAILURE() << spec << " was accepted";
  };
  refused("nan@5", "renamed: use state-nan@T:1");        // the old omav_sim spellings
  refused("jump@10:10", "renamed: use state-jump@T:METRES");
  refused("attitude@15:90", "renamed: use state-attitude@T:DEGREES");
  refused("spike@3:1", "unknown kind 'spike'");
  refused("state-nan", "expected KIND@SECONDS");
  refused("state-nan@x", "expected a time");
  refused("state-nan@-1", "expected a time");
  refused("state-nan@1:0.5", "integer");
  refused("state-stale@1:3", "takes no magnitude");
  refused("state-jump@2", "given twice");
  refused("cpu-freeze@1:5000", "(0, 1000] ms");
  refused("state-future@1:0", "(0, 1e9] s");
}

int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = kSim + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int status = pclose(p);
  return WEXITSTATUS(status);
}

TEST(OmavSimCli, WritesMetricsAndLog) {
  const std::string out = std::string(OMAV_BINARY_DIR) + "/test_out_cli";
  std::string o;
  ASSERT_EQ(run_cli("--config " + kConfig + " --controller pd --scenario hover --duration 1 --out " + out, o), 0) << o;
  EXPECT_NE(o.find("yaw [deg]"), std::string::npos);
  FILE* f = std::fopen((out + "/metrics.json").c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  f = std::fopen((out + "/log.csv").c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
}

// Issue 15: a failed output is reported, the other outputs are still attempted, exit != 0.
// /dev/full accepts the open and fails the write; a directory in place of log.csv fails the
// open; metrics.json (a normal file) must still be written in the second case.
TEST(OmavSimCli, UnwritableOutputsAreEachReportedAndTheOthersWritten) {
  const std::string out = std::string(OMAV_BINARY_DIR) + "/test_out_cli_unwritable";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out + "/log.csv");  // a directory where the file goes
  std::string o;
  EXPECT_EQ(run_cli("--config " + kConfig + " --controller pd --scenario hover --duration 0.5 --out " + out, o), 2);
  EXPECT_NE(o.find("cannot write " + out + "/log.csv"), std::string::npos) << o;
  EXPECT_TRUE(std::filesystem::is_regular_file(out + "/metrics.json")) << "the other output is still written";
  EXPECT_GT(std::filesystem::file_size(out + "/metrics.json"), 100u);
}

TEST(OmavSimCli, UnknownFlagFails) {
  std::string o;
  EXPECT_NE(run_cli("--config " + kConfig + " --bogus", o), 0);
  EXPECT_NE(o.find("bogus"), std::string::npos) << o;
}

TEST(OmavSimCli, UnknownControllerFailsAndListsChoices) {
  std::string o;
  EXPECT_NE(run_cli("--config " + kConfig + " --controller lqr", o), 0);
  EXPECT_NE(o.find("pd"), std::string::npos) << o;
}

TEST(OmavSimCli, MalformedNumberFails) {
  std::string o;
  EXPECT_NE(run_cli("--config " + kConfig + " --duration abc", o), 0);
  for (const char* d : {"0", "-1", "inf", "nan", "1e12"}) {
    EXPECT_NE(run_cli("--config " + kConfig + " --duration " + d, o), 0) << d;
    EXPECT_NE(o.find("duration"), std::string::npos) << d << ": " << o;
  }
  EXPECT_NE(o.find("duration"), std::string::npos) << o;
}

TEST(OmavSimCli, UnknownScenarioNamesTheKey) {
  std::string o;
  EXPECT_EQ(run_cli("--config " + kConfig + " --scenario loop", o), 2);
  EXPECT_NE(o.find("scenarios.loop"), std::string::npos) << o;
}

}  // namespace
}  // namespace omav::simrun
