// Issue 12 acceptance: the figure eight exported to CSV at 100 Hz and flown by
// `omav_sim --trajectory` tracks within 10 % of the analytic scenario (position and attitude
// RMSE per axis, nmpc-ekf, default disturbances), both runs through the binary, compared on
// their metrics.json. And a bad file stops omav_sim and omav_fc before arming, naming the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";
const std::string kFc = std::string(OMAV_BINARY_DIR) + "/app/omav_fc/omav_fc";
const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
const std::string kDir = std::string(OMAV_BINARY_DIR) + "/trajectory_acceptance";

int run(const std::string& cmd, std::string& output) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[512];
  output.clear();
  while (std::fgets(buf, sizeof buf, p) != nullptr) output += buf;
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// The reference columns of a log.csv (x_ref_m .. roll_ref_rad), one row per allocation tick.
std::vector<std::vector<double>> reference_columns(const std::string& dir) {
  std::ifstream f(dir + "/log.csv");
  EXPECT_TRUE(f.good()) << dir;
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line.rfind("t_s,x_ref_m,y_ref_m,z_ref_m,yaw_ref_rad,pitch_ref_rad,roll_ref_rad,", 0), 0u) << line;
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::size_t pos = 0;
    for (int c = 0; c < 7; ++c) {
      const std::size_t next = line.find(',', pos);
      r.push_back(std::stod(line.substr(pos, next - pos)));
      pos = next + 1;
    }
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json metrics(const std::string& dir) {
  std::ifstream f(dir + "/metrics.json");
  EXPECT_TRUE(f.good()) << dir;
  return nlohmann::json::parse(f);
}

TEST(TrajectoryAcceptance, FigureEightFromItsCsvTracksWithinTenPercentOfTheAnalyticOne) {
  std::filesystem::remove_all(kDir);
  std::filesystem::create_directories(kDir);
  const std::string csv = kDir + "/fig8.csv";
  std::string out;
  ASSERT_EQ(run(kSim + " --config " + kConfig + " --scenario figure8 --export-trajectory " + csv + " --rate 100", out), 0)
      << out;
  ASSERT_EQ(out.find("warning"), std::string::npos) << out;
  const std::string common = kSim + " --config " + kConfig + " --controller nmpc-ekf --disturbance default";
  ASSERT_EQ(run(common + " --scenario figure8 --out " + kDir + "/analytic", out), 0) << out;
  ASSERT_EQ(run(common + " --trajectory " + csv + " --out " + kDir + "/file", out), 0) << out;
  // Both flew the same path: the logged references agree to the log's 6 significant digits.
  const auto ra = reference_columns(kDir + "/analytic"), rf = reference_columns(kDir + "/file");
  ASSERT_EQ(ra.size(), rf.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i)
    for (std::size_t c = 0; c < 7; ++c) worst = std::max(worst, std::abs(ra[i][c] - rf[i][c]));
  EXPECT_LT(worst, 2e-5) << "largest difference of t, x/y/z_ref [m], yaw/pitch/roll_ref [rad]";
  const nlohmann::json a = metrics(kDir + "/analytic"), f = metrics(kDir + "/file");
  EXPECT_EQ(f["scenario"], "trajectory:" + csv);
  EXPECT_EQ(f["controller"], "nmpc-ekf");
  EXPECT_NEAR(f["duration_s"].get<double>(), a["duration_s"].get<double>(), 0.01) << "flown to its end (30 s)";
  for (const char* group : {"position_rmse_m", "attitude_rmse_deg"}) {
    for (const auto& [axis, value] : a[group].items()) {
      const double ana = value.get<double>(), file = f[group][axis].get<double>();
      std::printf("%s %-5s analytic %.5f  from csv %.5f  ratio %.4f\n", group, axis.c_str(), ana, file, file / ana);
      EXPECT_GT(ana, 0.0);
      EXPECT_LE(file, 1.10 * ana) << group << " " << axis;
    }
  }
}

TEST(TrajectoryAcceptance, OmavFcFliesAFileInsteadOfTheScenario) {
  // Without real-time attributes (a shared CI machine): this checks the wiring, not timing.
  std::filesystem::create_directories(kDir);
  const std::string csv = kDir + "/fig8_fc.csv";
  std::string out;
  ASSERT_EQ(run(kSim + " --config " + kConfig + " --scenario figure8 --duration 2 --export-trajectory " + csv, out), 0) << out;
  ASSERT_EQ(run(kFc + " --arm auto --hal sim --no-rt --config " + kConfig + " --trajectory " + csv + " --out " + kDir + "/fc", out), 0)
      << out;
  EXPECT_NE(out.find("armed and tracking"), std::string::npos) << out;
  const nlohmann::json m = metrics(kDir + "/fc");
  EXPECT_EQ(m["scenario"], "trajectory:" + csv);
  EXPECT_NEAR(m["duration_s"].get<double>(), 2.0, 0.1) << "the file's duration";
  std::string both;
  EXPECT_NE(run(kFc + " --arm auto --hal sim --no-rt --config " + kConfig + " --scenario hover --trajectory " + csv, both), 0);
  EXPECT_NE(both.find("excludes"), std::string::npos) << both;
}

TEST(TrajectoryAcceptance, ABadFileStopsBothBinariesBeforeArmingNamingTheLine) {
  std::filesystem::create_directories(kDir);
  const std::string bad = kDir + "/bad.csv";
  {
    std::ofstream f(bad);
    f << "# repeated time on line 5\nt_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
    for (const char* t : {"0", "0.01", "0.01", "0.02", "0.03", "0.04"}) f << t << ",0,0,1,1,0,0,0\n";
  }
  std::string out;
  EXPECT_EQ(run(kSim + " --config " + kConfig + " --trajectory " + bad + " --out " + kDir + "/bad_sim", out), 2);
  EXPECT_NE(out.find(bad + ":5: repeated time 0.01 s"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(kDir + "/bad_sim/metrics.json"));
  EXPECT_EQ(run(kFc + " --arm auto --hal sim --no-rt --config " + kConfig + " --trajectory " + bad + " --out " + kDir + "/bad_fc", out), 2);
  EXPECT_NE(out.find("not armed"), std::string::npos) << out;
  EXPECT_NE(out.find(bad + ":5: repeated time 0.01 s"), std::string::npos) << out;
  EXPECT_EQ(out.find("armed and tracking"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(kDir + "/bad_fc/log.csv"));
}

}  // namespace
