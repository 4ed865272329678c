#include "app/omav_sim/sim_runner.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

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

TEST(SimRunner, ControlAllocationAndPlantStepsDoNotAllocate) {
  // The hook brackets the timed loop: state sampling, the control step (PD), the allocation
  // step, the HAL write, the plant step and the log push all run inside it.
  SimOptions o;
  o.controller = "pd";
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
  EXPECT_NE(o.find("duration"), std::string::npos) << o;
}

TEST(OmavSimCli, UnknownScenarioNamesTheKey) {
  std::string o;
  EXPECT_EQ(run_cli("--config " + kConfig + " --scenario loop", o), 2);
  EXPECT_NE(o.find("scenarios.loop"), std::string::npos) << o;
}

}  // namespace
}  // namespace omav::simrun
