#include "app/trajectory/trajectory_export.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "app/trajectory/trajectory_file.hpp"

namespace omav::trajectory {

std::string export_trajectory_text(const Reference& ref, const ExportOptions& o) {
  if (!std::isfinite(o.rate_hz) || o.rate_hz < 1.0 / kMaxSpacing_s || o.rate_hz > 1e4)
    throw std::invalid_argument("--rate " + std::to_string(o.rate_hz) + ": expected 10 .. 10000 Hz (spacing at most " +
                                std::to_string(kMaxSpacing_s) + " s)");
  if (!std::isfinite(o.duration_s) || !(o.duration_s > 0.0))
    throw std::invalid_argument("duration " + std::to_string(o.duration_s) + ": expected a finite number of seconds > 0");
  std::vector<double> times;
  const double grid = std::floor(o.duration_s * o.rate_hz + 1e-9);
  if (grid + 2.0 > static_cast<double>(SampledTrajectory::kCapacity))
    throw std::invalid_argument("duration " + std::to_string(o.duration_s) + " s at " + std::to_string(o.rate_hz) +
                                " Hz needs more than " + std::to_string(SampledTrajectory::kCapacity) +
                                " rows (the fixed capacity): lower --rate or --duration");
  for (long k = 0; k <= static_cast<long>(grid); ++k) times.push_back(static_cast<double>(k) / o.rate_hz);
  if (o.duration_s - times.back() > 1e-9) times.push_back(o.duration_s);

  std::string out;
  if (!o.comment.empty()) out += "# " + o.comment + "\n";
  const std::vector<std::string>& cols = all_columns();
  const std::size_t ncols = o.pose_only ? required_columns().size() : cols.size();
  for (std::size_t c = 0; c < ncols; ++c) out += (c ? "," : "") + cols[c];
  out += "\n";
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.15g", v);
    out += buf;
  };
  for (double t : times) {
    const ReferencePoint r = ref.evaluate(t);
    std::snprintf(buf, sizeof buf, "%.15g", t);  // 10 digits made a last row at 30.000000002 s read "30"
    out += buf;
    for (int k = 0; k < 3; ++k) put(r.p_W_m(k));
    const Quat q = r.q_WB.normalized();
    put(q.w()), put(q.x()), put(q.y()), put(q.z());
    if (!o.pose_only) {
      for (int k = 0; k < 3; ++k) put(r.v_W_m_s(k));
      for (int k = 0; k < 3; ++k) put(r.w_B_rad_s(k));
      for (int k = 0; k < 3; ++k) put(r.a_W_m_s2(k));
    }
    out += "\n";
  }
  return out;
}

void export_trajectory_file(const Reference& ref, const ExportOptions& o, const std::string& path) {
  const std::string text = export_trajectory_text(ref, o);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path + " (write failed)");
}

}  // namespace omav::trajectory
