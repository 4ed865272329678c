#include "app/trajectory/trajectory_feasibility.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/nmpc/nmpc_cost.hpp"

namespace omav::trajectory {

WrenchAndRate required_wrench(const nmpc::ModelParams& m, const ReferencePoint& r) noexcept {
  WrenchAndRate w;
  w.wrench = nmpc::wrench_feedforward(m, r);
  const Vec3 f = w.wrench.head<3>();
  const Vec3& om = r.w_B_rad_s;
  const Vec3 Jw = m.J_B_kg_m2 * om;
  w.rate.head<3>() = m.mass_kg * (r.q_WB.conjugate() * r.j_W_m_s3) - om.cross(f);
  w.rate.tail<3>() = m.J_B_kg_m2 * r.wddot_B_rad_s3 + r.wdot_B_rad_s2.cross(Jw) + om.cross(m.J_B_kg_m2 * r.wdot_B_rad_s2);
  return w;
}

std::vector<Violation> find_violations(const SampledTrajectory& t, const RigidBodyParams& body,
                                       const nmpc::NmpcParams& b) {
  const nmpc::ModelParams m = nmpc::ModelParams::from(body);
  Violation worst[12];
  for (int c = 0; c < 12; ++c) worst[c].component = c;
  // Relative slack for rounding only: a bound met exactly is feasible.
  auto check = [&](int c, double value, double lo, double hi, std::size_t row, double ts) {
    const double tol = 1e-9 * (1.0 + std::abs(hi));
    double excess = 0.0, bound = 0.0;
    if (!std::isfinite(value)) {  // an overflowing curve (NaN passes both tests below)
      excess = std::numeric_limits<double>::infinity();
      bound = value < 0.0 ? lo : hi;
    } else if (value > hi + tol) {
      excess = value - hi;
      bound = hi;
    } else if (value < lo - tol) {
      excess = lo - value;
      bound = lo;
    } else {
      return;
    }
    if (excess > worst[c].excess) worst[c] = {c, row, ts, value, bound, excess};
  };
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int subs = i + 1 < n ? kSubSamples : 1;
    for (int s = 0; s < subs; ++s) {
      const double ts = i + 1 < n ? t.knot_time_s(i) + (t.knot_time_s(i + 1) - t.knot_time_s(i)) * s / kSubSamples
                                  : t.knot_time_s(i);
      const WrenchAndRate w = required_wrench(m, t.evaluate(ts));
      for (int k = 0; k < 3; ++k) {
        check(k, w.wrench(k), b.f_min_B_N(k), b.f_max_B_N(k), i, ts);
        check(3 + k, w.wrench(3 + k), -b.tau_max_B_Nm(k), b.tau_max_B_Nm(k), i, ts);
        check(6 + k, w.rate(k), -b.fdot_max_B_N_s(k), b.fdot_max_B_N_s(k), i, ts);
        check(9 + k, w.rate(3 + k), -b.taudot_max_B_Nm_s(k), b.taudot_max_B_Nm_s(k), i, ts);
      }
    }
  }
  std::vector<Violation> out;
  for (const Violation& v : worst)
    if (v.excess > 0.0) out.push_back(v);
  return out;
}

namespace {
struct ComponentText {
  const char* name;
  const char* unit;
  const char* key;  // the nmpc.bounds key (upper; the lower force bound has its own)
};
constexpr ComponentText kText[4] = {{"body force f", "N", "force_max_B_N"},
                                    {"body torque tau", "N m", "torque_max_B_Nm"},
                                    {"body force rate fdot", "N/s", "force_rate_max_B_N_s"},
                                    {"body torque rate taudot", "N m/s", "torque_rate_max_B_Nm_s"}};

std::string describe(const TrajectoryTable& table, const Violation& v) {
  const ComponentText& c = kText[v.component / 3];
  const char axis = "xyz"[v.component % 3];
  const bool at_row = v.t_s == table.samples[v.row].t_s;
  const char* key = (v.component < 3 && v.value < v.bound) ? "force_min_B_N" : c.key;  // below f_min
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s:%d: t = %.4f s%s: %s_%c = %.4g %s is beyond the NMPC bound %.4g %s (nmpc.bounds.%s) by %.4g %s",
                table.file.c_str(), table.lines[v.row], v.t_s, at_row ? "" : " (between this row and the next)",
                c.name, axis, v.value, c.unit, v.bound, c.unit, key, v.excess, c.unit);
  return buf;
}
}  // namespace

void check_feasible(const TrajectoryTable& table, const SampledTrajectory& t, const RigidBodyParams& body,
                    const nmpc::NmpcParams& bounds) {
  const std::vector<Violation> v = find_violations(t, body, bounds);
  if (v.empty()) return;
  std::string text = "dynamically infeasible: the trajectory needs a wrench or wrench rate beyond the NMPC bounds "
                     "(for the model of the vehicle: section, without disturbances; the worst point of each component):";
  for (const Violation& x : v) text += "\n  " + describe(table, x);
  throw TrajectoryFileError(table.file, table.lines[v.front().row], text);
}

}  // namespace omav::trajectory
