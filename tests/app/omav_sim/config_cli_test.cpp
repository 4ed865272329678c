// Issue 15 item 4 through the programs: omav_sim and omav_fc refuse an implausible value, an
// unknown key (also in a section the program does not read), a duplicate key and an oversized
// file with exit code 2 and a message naming the file and the key (or the size).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";
const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";
const std::string kFc = std::string(OMAV_BINARY_DIR) + "/app/omav_fc/omav_fc";

std::string shipped_text() {
  std::ifstream f(kConfig);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  return i == std::string::npos ? s : s.replace(i, from.size(), to);
}

std::string write_config(const std::string& name, const std::string& text) {
  const std::string dir = std::string(OMAV_BINARY_DIR) + "/config_cli_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

int run(const std::string& cmd, std::string& output) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int status = pclose(p);
  return WEXITSTATUS(status);
}

std::string out_dir() { return std::string(OMAV_BINARY_DIR) + "/config_cli_test/out"; }

TEST(ConfigCli, OmavSimRefusesATenGramVehicle) {
  // Issue 15: mass 0.01 kg flew a 1 km-RMSE "flight" and exited 0.
  const std::string cfg = write_config("light.yaml", replace(shipped_text(), "  mass_kg: 4.5", "  mass_kg: 0.01"));
  std::string o;
  EXPECT_EQ(run(kSim + " --config " + cfg + " --scenario hover --duration 1 --out " + out_dir(), o), 2) << o;
  EXPECT_NE(o.find(cfg + ": vehicle.mass_kg: expected a number in [0.1, 100] kg (a flying OMAV's mass), got 0.01"),
            std::string::npos)
      << o;
}

TEST(ConfigCli, OmavSimRefusesAnUnknownKeyEvenInASectionItDoesNotRead) {
  // omav_sim reads no `runtime:`; a misspelt runtime key still fails, a correct one does not.
  const std::string cfg = write_config("typo.yaml", replace(shipped_text(), "  lock_memory:", "  lock_memmory:"));
  std::string o;
  EXPECT_EQ(run(kSim + " --config " + cfg + " --scenario hover --duration 1 --out " + out_dir(), o), 2) << o;
  EXPECT_NE(o.find(cfg + ": runtime.lock_memmory: unknown key at line "), std::string::npos) << o;
  EXPECT_NE(o.find("(did you mean runtime.lock_memory?)"), std::string::npos) << o;
}

TEST(ConfigCli, OmavSimRefusesAnUnknownKeyInSet) {
  std::string o;
  EXPECT_EQ(run(kSim + " --config " + kConfig + " --scenario hover --duration 1 --set nmpc.aply=zoh --out " + out_dir(), o), 2)
      << o;
  EXPECT_NE(o.find("nmpc.aply: unknown key in --set (did you mean nmpc.apply?)"), std::string::npos) << o;
}

TEST(ConfigCli, OmavSimRefusesADuplicateKey) {
  const std::string cfg =
      write_config("dup.yaml", replace(shipped_text(), "  mass_kg: 4.5\n", "  mass_kg: 4.5\n  mass_kg: 45\n"));
  std::string o;
  EXPECT_EQ(run(kSim + " --config " + cfg + " --scenario hover --duration 1 --out " + out_dir(), o), 2) << o;
  const std::string t = shipped_text();
  const int line = 1 + static_cast<int>(std::count(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.find("  mass_kg:")), '\n'));
  EXPECT_NE(o.find(cfg + ": vehicle.mass_kg: duplicate key (lines " + std::to_string(line) + " and " +
                   std::to_string(line + 1) + "; give each key once)"),
            std::string::npos)
      << o;
}

TEST(ConfigCli, OmavFcRefusesAnUnknownSectionAndAnOversizedFileQuickly) {
  const std::string cfg = write_config("bogus.yaml", shipped_text() + "\nbogus:\n  x: 1\n");
  std::string o;
  EXPECT_EQ(run(kFc + " --arm auto --hal sim --no-rt --config " + cfg + " --duration 1 --out " + out_dir(), o), 2) << o;
  EXPECT_NE(o.find(cfg + ": bogus: unknown section at line "), std::string::npos) << o;

  const std::string big = write_config("big.yaml", shipped_text() + "# " + std::string(50u << 20, 'x') + "\n");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run(kSim + " --config " + big + " --out " + out_dir(), o), 2) << o;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_NE(o.find(big + ": (file): expected a config file of at most 1 MiB (1048576 bytes), got " +
                   std::to_string(std::filesystem::file_size(big)) + " bytes"),
            std::string::npos)
      << o;
  std::filesystem::remove(big);
}

}  // namespace
