// omav_sim's lock-step run of a trajectory file (--trajectory, app/trajectory): the flight
// loop (SampledTrajectory::evaluate in the NMPC's horizon, the PD input and the log) does not
// touch the heap, and the run is the file's, from its first point to its end.
#include <gtest/gtest.h>

#include "app/omav_sim/sim_runner.hpp"
#include "app/trajectory/trajectory_export.hpp"
#include "core/reference/harmonic_reference.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::simrun {
namespace {

const std::string kConfig = std::string(OMAV_SOURCE_DIR) + "/config/omav.yaml";

std::string write_figure8(double duration_s) {
  HarmonicReferenceParams p;
  p.ramp_s = 3.0;
  p.position_m[0] = {0.0, 1.0, 10.0};
  p.position_m[1] = {0.0, 0.5, 5.0};
  p.position_m[2] = {1.0, 0.0, 10.0};
  p.euler_rad[0] = {0.0, 0.3, 10.0};
  p.euler_rad[1] = {0.0, 0.2, 4.0};
  p.euler_rad[2] = {0.0, 0.2, 5.0};
  trajectory::ExportOptions eo;
  eo.duration_s = duration_s;
  eo.pose_only = true;
  const std::string path = std::string(OMAV_BINARY_DIR) + "/trajectory_sim_test.csv";
  trajectory::export_trajectory_file(HarmonicReference(p), eo, path);
  return path;
}

class TrajectorySimHeap : public ::testing::TestWithParam<const char*> {};

TEST_P(TrajectorySimHeap, FlyingATrajectoryFileDoesNotAllocateInTheLoop) {
  SimOptions o;
  o.controller = GetParam();
  o.trajectory = write_figure8(4.0);
  struct Ctx {
    std::size_t start{0}, count{0};
  } ctx;
  auto hook = [](bool begin, void* p) {
    auto* c = static_cast<Ctx*>(p);
    if (begin) c->start = test::heap_allocations();
    else c->count = test::heap_allocations() - c->start;
  };
  const SimRun r = run_simulation(config::YamlNode::load_file(kConfig), o, hook, &ctx);
  EXPECT_EQ(ctx.count, 0u);
  EXPECT_EQ(r.metrics.scenario, "trajectory:" + o.trajectory);
  ASSERT_FALSE(r.log.samples().empty());
  EXPECT_NEAR(r.log.samples().back().t_s, 4.0, 1e-9) << "flown to the file's end";
  EXPECT_LT(r.metrics.position[0].rmse, 0.02);
}
INSTANTIATE_TEST_SUITE_P(Controllers, TrajectorySimHeap, ::testing::Values("pd", "nmpc-ekf"));

}  // namespace
}  // namespace omav::simrun
