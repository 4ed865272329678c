#include "app/omav_fc/dds_thread_cpu.hpp"

#include <time.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace omav::fc {

namespace {
std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Each thread of this process that is not one of omav_fc's own (those keep the process name
// "omav_fc": the main thread and omav_fc's unnamed threads): f(its /proc/self/task/<tid>, name).
template <class F>
void for_each_library_thread(F&& f) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/self/task", ec)) {
    std::ifstream comm(e.path() / "comm");
    std::string name;
    if (!std::getline(comm, name) || name.empty() || name == "omav_fc") continue;
    f(e.path(), name);
  }
}
}  // namespace

void ThreadCpuMeter::start() noexcept {
  cpu0_ns_ = clock_ns(CLOCK_THREAD_CPUTIME_ID);
  wall0_ns_ = clock_ns(CLOCK_MONOTONIC);
}

void ThreadCpuMeter::begin() noexcept { begin_ns_ = clock_ns(CLOCK_THREAD_CPUTIME_ID); }

void ThreadCpuMeter::end() noexcept {
  per_wakeup_.record(clock_ns(CLOCK_THREAD_CPUTIME_ID) - begin_ns_);
  wakeups_.fetch_add(1, std::memory_order_relaxed);
}

void ThreadCpuMeter::finish() noexcept {
  cpu_ns_.store(clock_ns(CLOCK_THREAD_CPUTIME_ID) - cpu0_ns_, std::memory_order_relaxed);
  wall_ns_.store(clock_ns(CLOCK_MONOTONIC) - wall0_ns_, std::memory_order_relaxed);
}

nlohmann::json ThreadCpuMeter::summary() const {
  runtime::HistogramSnapshot h;
  per_wakeup_.snapshot(h);
  const double cpu_s = static_cast<double>(cpu_ns_.load()) * 1e-9;
  const double wall_s = static_cast<double>(wall_ns_.load()) * 1e-9;
  return {{"cpu_s", cpu_s},
          {"wall_s", wall_s},
          {"cpu_percent", wall_s > 0.0 ? 100.0 * cpu_s / wall_s : 0.0},
          {"wakeups", wakeups_.load()},
          {"per_wakeup_cpu_us",
           {{"n", h.n}, {"p50", h.quantile_us(0.5)}, {"p99", h.quantile_us(0.99)}, {"p999", h.quantile_us(0.999)},
            {"max", h.max_us()}}}};
}

nlohmann::json cyclone_threads_cpu() {
  const double tick_s = 1.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  std::map<std::string, double> by_name;
  for_each_library_thread([&](const std::filesystem::path& task, const std::string& name) {
    std::ifstream in(task / "stat");
    std::string line;
    if (!std::getline(in, line)) return;
    // pid (comm) state ... field 14 utime, 15 stime; comm may hold spaces: split at the last ')'.
    const auto close = line.rfind(')');
    if (close == std::string::npos || close + 2 > line.size()) return;
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && (rest >> field); ++i) {
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    by_name[name] += (utime + stime) * tick_s;
  });
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, s] : by_name) j[name] = s;
  return j;
}

nlohmann::json cyclone_threads_affinity() {
  std::map<std::string, std::set<std::string>> by_name;
  for_each_library_thread([&](const std::filesystem::path& task, const std::string& name) {
    std::ifstream in(task / "status");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("Cpus_allowed_list:", 0) == 0) by_name[name].insert(line.substr(line.find_first_not_of(" \t", 18)));
  });
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, lists] : by_name) j[name] = nlohmann::json(std::vector<std::string>(lists.begin(), lists.end()));
  return j;
}

}  // namespace omav::fc
