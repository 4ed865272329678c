// Dynamic feasibility (app/trajectory/trajectory_feasibility.hpp): the wrench rate is the
// derivative of the NMPC's feed-forward wrench, the figure eight is feasible under the
// shipped bounds, and a trajectory beyond a bound is refused naming line, time, component,
// the bound's key and the excess, which match an independent maximum over the analytic curve.
#include "app/trajectory/trajectory_feasibility.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>

#include "app/config/nmpc_config.hpp"
#include "app/config/vehicle_config.hpp"
#include "app/trajectory/trajectory_export.hpp"
#include "app/trajectory/trajectory_scenario.hpp"
#include "core/nmpc/nmpc_cost.hpp"
#include "core/reference/harmonic_reference.hpp"

namespace omav::trajectory {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

HarmonicReferenceParams figure8() {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  return p;
}

struct Fixture {
  config::VehicleConfig vehicle;
  nmpc::NmpcParams nmpc;
  TrajectoryTable table;
  std::unique_ptr<SampledTrajectory> traj;
};

Fixture make(const std::vector<std::string>& overrides = {}) {
  config::YamlNode root = config::YamlNode::load_file(kConfig);
  for (const auto& o : overrides) root.set_override(o);
  Fixture s;
  s.vehicle = config::parse_vehicle(root);
  s.nmpc = config::parse_nmpc(root, s.vehicle.limits);
  const HarmonicReference ref(figure8());
  ExportOptions eo;
  eo.duration_s = 30.0;
  s.table = parse_trajectory_text(export_trajectory_text(ref, eo), "fig8.csv");
  s.traj = std::make_unique<SampledTrajectory>();
  assign_table(s.table, *s.traj);
  return s;
}

std::string error_of(const Fixture& s) {
  try {
    check_feasible(s.table, *s.traj, s.vehicle.body, s.nmpc);
  } catch (const TrajectoryFileError& e) {
    return e.what();
  }
  return "";
}

TEST(TrajectoryFeasibility, WrenchRateIsTheDerivativeOfTheFeedForwardWrench) {
  const Fixture s = make();
  const nmpc::ModelParams m = nmpc::ModelParams::from(s.vehicle.body);
  constexpr double h = 1e-5;
  for (double t = 0.5; t < 29.5; t += 0.77) {
    const WrenchAndRate w = required_wrench(m, s.traj->evaluate(t));
    const Vec6 fd = (nmpc::wrench_feedforward(m, s.traj->evaluate(t + h)) -
                     nmpc::wrench_feedforward(m, s.traj->evaluate(t - h))) / (2 * h);
    EXPECT_LT((w.rate - fd).norm(), 1e-6 * (1 + fd.norm())) << t;
    EXPECT_LT((w.wrench - nmpc::wrench_feedforward(m, s.traj->evaluate(t))).norm(), 1e-12);
  }
}

TEST(TrajectoryFeasibility, TheFigureEightIsFeasibleUnderTheShippedBounds) {
  const Fixture s = make();
  EXPECT_TRUE(find_violations(*s.traj, s.vehicle.body, s.nmpc).empty());
  EXPECT_EQ(error_of(s), "");
}

// The largest |component| the analytic figure eight needs, on a 1 ms grid (independent of
// the file, the spline and the checker's sampling).
double analytic_max(int component) {
  const HarmonicReference ref(figure8());
  const config::VehicleConfig v = config::parse_vehicle(config::YamlNode::load_file(kConfig));
  const nmpc::ModelParams m = nmpc::ModelParams::from(v.body);
  double best = 0.0;
  for (double t = 0.0; t <= 30.0; t += 0.001) {
    const WrenchAndRate w = required_wrench(m, ref.evaluate(t));
    const double x = component < 6 ? w.wrench(component) : w.rate(component - 6);
    best = std::max(best, std::abs(x));
  }
  return best;
}

TEST(TrajectoryFeasibility, ALateralForceBoundIsReportedWithLineTimeAndExcess) {
  // The figure eight tilts up to 0.2 rad: |f_x| ≈ m g sin(0.2) ≈ 9 N > 5 N.
  const Fixture s = make({"nmpc.bounds.force_max_B_N=[5.0, 40.0, 90.0]"});
  const auto v = find_violations(*s.traj, s.vehicle.body, s.nmpc);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].component, 0);
  const double need = analytic_max(0);
  EXPECT_NEAR(std::abs(v[0].value), need, 0.01);
  EXPECT_NEAR(v[0].excess, need - 5.0, 0.01);
  const std::string msg = error_of(s);
  const int line = s.table.lines[v[0].row];
  EXPECT_EQ(msg.rfind("fig8.csv:" + std::to_string(line) + ": dynamically infeasible", 0), 0u) << msg;
  char expect[200];
  std::snprintf(expect, sizeof expect, "fig8.csv:%d: t = %.4f s", line, v[0].t_s);
  EXPECT_NE(msg.find(expect), std::string::npos) << msg;
  EXPECT_NE(msg.find("body force f_x = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(nmpc.bounds.force_max_B_N) by "), std::string::npos) << msg;
  // The time lies on the row the line names (or inside the interval after it).
  EXPECT_GE(v[0].t_s, s.table.samples[v[0].row].t_s);
  EXPECT_LT(v[0].t_s, s.table.samples[v[0].row].t_s + 0.01);
}

TEST(TrajectoryFeasibility, ALowerForceBoundAndRateBoundsAreEachReported) {
  // Hover needs f_z ≈ m g = 44 N: a lower bound of 50 N is passed from below; the torque-rate
  // bound of 0.05 N m/s and force-rate bound of 1 N/s are passed too.
  const Fixture s = make({"nmpc.bounds.force_min_B_N=[-40.0, -40.0, 50.0]",
                         "nmpc.bounds.force_rate_max_B_N_s=[1.0, 200.0, 200.0]",
                         "nmpc.bounds.torque_rate_max_B_Nm_s=[40.0, 0.05, 40.0]"});
  const auto v = find_violations(*s.traj, s.vehicle.body, s.nmpc);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].component, 2);
  EXPECT_DOUBLE_EQ(v[0].bound, 50.0);
  EXPECT_GT(v[0].value, 0.0);
  EXPECT_LT(v[0].value, 50.0);
  EXPECT_EQ(v[1].component, 6);
  EXPECT_NEAR(v[1].excess, analytic_max(6) - 1.0, 0.02 * analytic_max(6));
  EXPECT_EQ(v[2].component, 10);
  EXPECT_NEAR(v[2].excess, analytic_max(10) - 0.05, 0.05 * analytic_max(10));
  const std::string msg = error_of(s);
  EXPECT_NE(msg.find("body force f_z = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(nmpc.bounds.force_min_B_N)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("body force rate fdot_x = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(nmpc.bounds.force_rate_max_B_N_s)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("body torque rate taudot_y = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(nmpc.bounds.torque_rate_max_B_Nm_s)"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 3) << "one line per violated component";
}

TEST(TrajectoryFeasibility, AStepIsRefusedByTheScenarioLoader) {
  // A 0.5 m step in x within one 10 ms row: far beyond any force or rate bound.
  std::string text = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  for (int k = 0; k <= 100; ++k) text += std::to_string(0.01 * k) + (k < 50 ? ",0" : ",0.5") + ",0,1,1,0,0,0\n";
  const std::string path = std::string(OMAV_BINARY_DIR) + "/trajectory_feasibility_step.csv";
  { std::ofstream(path) << text; }
  try {
    load_trajectory_scenario(config::YamlNode::load_file(kConfig), path);
    FAIL() << "accepted";
  } catch (const TrajectoryFileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find("dynamically infeasible"), std::string::npos) << msg;
    EXPECT_NE(msg.find("body force f_x"), std::string::npos) << msg;
    EXPECT_NE(msg.find("body force rate fdot_x"), std::string::npos) << msg;
    // the step is between the rows at 0.49 s and 0.50 s (file lines 51 and 52); the stencil
    // spreads it over the neighbouring rows, the worst point is within them
    const std::smatch m = [&] {
      std::smatch r;
      std::regex_search(msg, r, std::regex("csv:([0-9]+): t = ([0-9.]+) s"));
      return r;
    }();
    ASSERT_EQ(m.size(), 3u) << msg;
    EXPECT_NEAR(std::stod(m[2]), 0.495, 0.03) << msg;
  }
}

TEST(TrajectoryFeasibility, TheExporterWritesALastRowJustAfterTheGridAsItsOwnTime) {
  // A duration 2e-9 s past the 100 Hz grid gets its own last row; its time must survive the
  // text (it was written with 10 digits, "30" twice, and refused as a repeated time).
  ExportOptions eo;
  eo.duration_s = 30.000000002;
  const TrajectoryTable t = parse_trajectory_text(export_trajectory_text(HarmonicReference(figure8()), eo), "e.csv");
  ASSERT_EQ(t.samples.size(), 3002u);
  EXPECT_DOUBLE_EQ(t.samples.back().t_s, 30.000000002);
  EXPECT_DOUBLE_EQ(t.samples[t.samples.size() - 2].t_s, 30.0);
}

TEST(TrajectoryFeasibility, AnOverflowingTrajectoryIsRefusedNotFlown) {
  // x jumping between -1e300 and 1e300 m every 10 ms: finite in the file, but the curve's
  // acceleration overflows (inf, and NaN where inf - inf meets). A NaN wrench compares false
  // with every bound, so it must count as beyond them.
  std::string text = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  for (int k = 0; k <= 10; ++k) text += std::to_string(0.01 * k) + (k % 2 ? ",1e300" : ",-1e300") + ",0,1,1,0,0,0\n";
  const std::string path = std::string(OMAV_BINARY_DIR) + "/trajectory_feasibility_huge.csv";
  { std::ofstream(path) << text; }
  try {
    load_trajectory_scenario(config::YamlNode::load_file(kConfig), path);
    FAIL() << "accepted";
  } catch (const TrajectoryFileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find("dynamically infeasible"), std::string::npos) << msg;
    EXPECT_NE(msg.find("body force f_x"), std::string::npos) << msg;
  }
}

TEST(TrajectoryFeasibility, TheLoaderFliesTheFileToItsEnd) {
  const Fixture s = make();
  const std::string path = std::string(OMAV_BINARY_DIR) + "/trajectory_feasibility_fig8.csv";
  ExportOptions eo;
  eo.duration_s = 12.5;
  eo.rate_hz = 40.0;
  export_trajectory_file(HarmonicReference(figure8()), eo, path);
  const config::Scenario sc = load_trajectory_scenario(config::YamlNode::load_file(kConfig), path);
  EXPECT_EQ(sc.name, "trajectory:" + path);
  EXPECT_DOUBLE_EQ(sc.duration_s, 12.5);
  const HarmonicReference ref(figure8());
  for (double t = 0.0; t <= 12.5; t += 0.1)
    EXPECT_LT((sc.reference->evaluate(t).p_W_m - ref.evaluate(t).p_W_m).norm(), 1e-5) << t;
}

}  // namespace
}  // namespace omav::trajectory
