#pragma once
// Helpers shared by the omav_fc end-to-end tests (tests/app/runtime/omav_fc/*_test.cpp): a
// fresh temp folder per case, fork/exec of the binaries with stdout+stderr into a file, the
// runtime.json / log.csv readers, the shipped config with text replaced, and the check that the
// real-time threads made no heap allocation and took no lock after arming (issue 15 item 7).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace omav::fc_test {

namespace fs = std::filesystem;
using nlohmann::json;

inline const std::string kFc = std::string(OMAV_BINARY_DIR) + "/app/omav_fc/omav_fc";
inline const std::string kSim = std::string(OMAV_BINARY_DIR) + "/app/omav_sim/omav_sim";
inline const std::string kCtl = std::string(OMAV_BINARY_DIR) + "/app/omav_ctl/omav_ctl";
inline const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

/// An empty folder <tmp>/<suite>_<pid>/<name> (suite: the running test's suite name).
inline fs::path fresh_dir(const std::string& name) {
  const ::testing::TestInfo* ti = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string suite = ti != nullptr ? ti->test_suite_name() : "omav_fc_test";
  const fs::path d = fs::temp_directory_path() / (suite + "_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// fork/exec argv with stdout+stderr into `out`; returns the pid (-1 if fork failed).
/// `unprivileged`: no real-time priority allowed, and as root drop to nobody (65534).
inline pid_t spawn(const std::vector<std::string>& argv, const fs::path& out, bool unprivileged = false) {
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
  return pid;
}

/// The exit code, or 128 + the signal that ended it.
inline int wait_exit(pid_t pid) {
  if (pid < 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline json load(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  json j;
  if (in.good()) in >> j;
  return j;
}

/// The shipped config with each (text, replacement) applied once, written to dir/omav.yaml.
inline fs::path config_with(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string y = read_text(kConfig);
  for (const auto& [a, b] : edits) {
    const auto i = y.find(a);
    EXPECT_NE(i, std::string::npos) << a;
    if (i != std::string::npos) y.replace(i, a.size(), b);
  }
  const fs::path p = dir / "omav.yaml";
  std::ofstream(p) << y;
  return p;
}

/// A log.csv (the file both omav_sim and omav_fc write): header and complete numeric rows.
struct LogCsv {
  std::vector<std::string> head;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& n) const {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == n) return i;
    ADD_FAILURE() << "no column " << n;
    return 0;
  }
};
inline LogCsv read_log(const fs::path& csv) {
  LogCsv l;
  std::ifstream in(csv);
  EXPECT_TRUE(in.good()) << csv;
  std::string line;
  std::getline(in, line);
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) l.head.push_back(c);
  }
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::atof(c.c_str()));
    if (v.size() >= l.head.size()) l.rows.push_back(std::move(v));
  }
  return l;
}

/// Every real-time thread made no heap allocation and took no lock after arming (runtime.json).
inline void expect_rt_threads_heap_and_lock_free(const json& rt) {
  ASSERT_TRUE(rt["monitor"]["hooks_installed"].get<bool>());
  for (const char* name : {"alloc", "nmpc", "sim"}) {
    const json& th = rt["threads"][name];
    EXPECT_EQ(th["heap_allocations_after_arm"].get<std::uint64_t>(), 0u) << name;
    EXPECT_EQ(th["lock_acquisitions_after_arm"].get<std::uint64_t>(), 0u) << name;
  }
}

}  // namespace omav::fc_test
