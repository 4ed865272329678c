// ControlTask (app/flight/control_task.hpp): the plan starts at the stamp of the state sample
// it was computed from (ControllerInput::t_s is "time of the state sample"), the wrench
// being applied is taken from the running trajectory at that time, prepare() is asked for
// the next sample time, and unusable samples never reach the controller.
#include "app/flight/control_task.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/reference/reference.hpp"

namespace omav::flight {
namespace {

class RecordingController final : public WrenchController {
 public:
  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override {
    ++calls;
    last = in;
    out.t0_s = in.t_s;
    out.w0 = in.w_applied;
    out.wdot = Vec6::Constant(1.0);
    out.segment_s = 0.05;
    out.valid = true;
    return status;
  }
  void prepare(double t_next_s) noexcept override { prepared_for = t_next_s; }
  const char* name() const noexcept override { return "recording"; }
  int calls{0};
  ControllerStatus status{ControllerStatus::kOk};
  ControllerInput last;
  double prepared_for{std::nan("")};
};

class FixedState final : public hal::StateInput {
 public:
  bool read_latest(hal::StateMeasurement& out) noexcept override {
    if (!has) return false;
    out = m;
    return true;
  }
  bool has{false};
  hal::StateMeasurement m;
};

class HoverReference final : public Reference {
 public:
  ReferencePoint evaluate(double) const noexcept override { return ReferencePoint{}; }
  const char* name() const noexcept override { return "hover"; }
};

ControlTaskParams params() {
  ControlTaskParams p;
  p.period_s = 0.01;
  p.age.stale_after_ns = 30'000'000;
  p.age.future_tolerance_ns = 5'000'000;
  p.model.mass_kg = 4.5;
  p.model.J_B_kg_m2 = Vec3(0.1, 0.1, 0.2).asDiagonal();
  return p;
}

TEST(ControlTask, PlansFromTheSampleStampWithTheWrenchAppliedThen) {
  RecordingController c;
  HoverReference ref;
  FixedState st;
  ControlTask task(c, ref, st, params());
  st.has = true;
  st.m.valid = true;
  st.m.stamp_ns = 2'000'000'000;  // 2.000 s
  st.m.x.p_W_m = Vec3(0.1, 0.2, 0.3);
  // The trajectory being applied: w(t) = w0 + 1·(t − 1.995 s) per component.
  WrenchTrajectory traj;
  traj.t0_s = 1.995;
  traj.w0 = Wrench::from_stacked(Vec6::Constant(2.0));
  traj.wdot = Vec6::Constant(1.0);
  traj.segment_s = 0.05;
  traj.valid = true;
  // The tick runs 0.5 ms after the sample (omav_fc's NMPC phase).
  const ControlTickResult r = task.step(2'000'500'000, Disturbance{}, traj);
  ASSERT_TRUE(r.state_ok);
  ASSERT_EQ(c.calls, 1);
  EXPECT_DOUBLE_EQ(c.last.t_s, 2.0);
  EXPECT_NEAR((c.last.w_applied.stacked() - Vec6::Constant(2.0 + 0.005)).norm(), 0.0, 1e-12);
  EXPECT_EQ(c.last.x.p_W_m, st.m.x.p_W_m);
  EXPECT_DOUBLE_EQ(traj.t0_s, 2.0);           // the new plan starts at the sample's time
  EXPECT_TRUE(r.planned);
  // The preparation is off the latency path: not in step(), only when asked afterwards.
  EXPECT_TRUE(std::isnan(c.prepared_for));
  task.prepare();
  EXPECT_DOUBLE_EQ(c.prepared_for, 2.0 + 0.01);  // the next sample's time
  c.prepared_for = std::nan("");
  task.prepare();                                 // once per step()
  EXPECT_TRUE(std::isnan(c.prepared_for));
}

TEST(ControlTask, StaleNonFiniteAndInvalidSamplesNeverReachTheController) {
  RecordingController c;
  HoverReference ref;
  FixedState st;
  ControlTask task(c, ref, st, params());
  WrenchTrajectory traj;
  EXPECT_FALSE(task.step(0, Disturbance{}, traj).state_ok);  // no sample yet
  EXPECT_EQ(task.counters().no_state, 1u);

  st.has = true;
  st.m.valid = true;
  st.m.stamp_ns = 1'000'000'000;
  EXPECT_FALSE(task.step(1'031'000'000, Disturbance{}, traj).state_ok);  // 31 ms > 30 ms
  EXPECT_EQ(task.counters().stale_state, 1u);
  EXPECT_TRUE(task.step(1'029'000'000, Disturbance{}, traj).state_ok);   // 29 ms: fine
  EXPECT_EQ(c.calls, 1);

  st.m.x.p_W_m.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(task.step(1'005'000'000, Disturbance{}, traj).state_ok);
  st.m.x.p_W_m.x() = 0.0;
  st.m.valid = false;
  EXPECT_FALSE(task.step(1'005'000'000, Disturbance{}, traj).state_ok);
  EXPECT_EQ(task.counters().invalid_state, 2u);
  EXPECT_EQ(c.calls, 1);

  // Stamped in the future (issue 15): 5 ms ahead is tolerated, 6 ms and INT64_MAX are not.
  st.m.valid = true;
  st.m.stamp_ns = 1'005'000'000;
  EXPECT_TRUE(task.step(1'000'000'000, Disturbance{}, traj).state_ok);
  st.m.stamp_ns = 1'006'000'000;
  EXPECT_FALSE(task.step(1'000'000'000, Disturbance{}, traj).state_ok);
  st.m.stamp_ns = INT64_MAX;
  EXPECT_FALSE(task.step(1'000'000'000, Disturbance{}, traj).state_ok);
  st.m.stamp_ns = INT64_MIN;
  EXPECT_FALSE(task.step(1'000'000'000, Disturbance{}, traj).state_ok);
  EXPECT_EQ(task.counters().stale_state, 4u);
  EXPECT_EQ(c.calls, 2);
}

// Controllers see flight time: the sample's stamp minus the time origin (take-off).
TEST(ControlTask, ControllersSeeFlightTimeFromTheTimeOrigin) {
  RecordingController c;
  HoverReference ref;
  FixedState st;
  ControlTask task(c, ref, st, params());
  task.set_time_origin(7'000'000'000);
  st.has = true;
  st.m.valid = true;
  st.m.stamp_ns = 7'250'000'000;
  WrenchTrajectory traj;
  ASSERT_TRUE(task.step(7'251'000'000, Disturbance{}, traj).state_ok);
  EXPECT_DOUBLE_EQ(c.last.t_s, 0.25);
  EXPECT_DOUBLE_EQ(traj.t0_s, 0.25);
}


// Issue 14: an NMPC whose QP ended early (iteration cap, feedback deadline) reports
// kNotConverged; its plan is still flown and the tick is counted (runtime.json, health.csv).
TEST(ControlTask, NotConvergedPlansAreUsedAndCounted) {
  RecordingController c;
  HoverReference ref;
  FixedState st;
  st.has = true;
  st.m.valid = true;
  st.m.stamp_ns = 1'000'000'000;
  ControlTask task(c, ref, st, params());
  WrenchTrajectory traj;
  c.status = ControllerStatus::kNotConverged;
  const ControlTickResult r = task.step(1'000'000'000, Disturbance{}, traj);
  EXPECT_TRUE(r.planned);
  EXPECT_TRUE(traj.valid);
  EXPECT_EQ(task.counters().not_converged, 1u);
  EXPECT_EQ(task.counters().controller_errors, 1u);
  c.status = ControllerStatus::kFailed;  // a failure is an error but not "not converged"
  st.m.stamp_ns += 10'000'000;
  task.step(1'010'000'000, Disturbance{}, traj);
  EXPECT_EQ(task.counters().not_converged, 1u);
  EXPECT_EQ(task.counters().controller_errors, 2u);
}

// Issue 14: a QP the feedback time budget ended (kDeadline) is a not-converged tick whose plan
// is flown, counted as a deadline exit as well (runtime.json control_task.deadline_exits).
TEST(ControlTask, DeadlinePlansAreUsedAndCountedAsNotConvergedAndAsDeadlineExits) {
  RecordingController c;
  HoverReference ref;
  FixedState st;
  st.has = true;
  st.m.valid = true;
  st.m.stamp_ns = 1'000'000'000;
  ControlTask task(c, ref, st, params());
  WrenchTrajectory traj;
  c.status = ControllerStatus::kDeadline;
  const ControlTickResult r = task.step(1'000'000'000, Disturbance{}, traj);
  EXPECT_EQ(r.status, ControllerStatus::kDeadline);
  EXPECT_TRUE(r.planned);
  EXPECT_TRUE(traj.valid);
  EXPECT_EQ(task.counters().not_converged, 1u);
  EXPECT_EQ(task.counters().deadline_exits, 1u);
  c.status = ControllerStatus::kNotConverged;  // the iteration cap: not a deadline exit
  st.m.stamp_ns += 10'000'000;
  task.step(1'010'000'000, Disturbance{}, traj);
  EXPECT_EQ(task.counters().not_converged, 2u);
  EXPECT_EQ(task.counters().deadline_exits, 1u);
}

}  // namespace
}  // namespace omav::flight
