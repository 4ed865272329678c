#include "app/telemetry/run_log.hpp"

#include "app/telemetry/log_csv.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace omav::telemetry {

void RunLog::write_csv(const std::string& path, int n_units, int n_rotors) const {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error("cannot write " + path);
  FILE* o = f.get();
  write_log_csv_header(o, n_units, n_rotors);
  for (const LogSample& s : samples_) write_log_csv_row(o, s, n_units, n_rotors);
  if (std::ferror(o)) throw std::runtime_error("error writing " + path);
}

}  // namespace omav::telemetry
