// FlightStep (app/flight/flight_step.hpp) in lock-step: no threads, no wall clock, every
// `now` chosen by the test. Gating with the age rule, EKF resync after a gap, every failsafe
// transition and its recovery through the real step, the take-off instant, the wrench-segment
// rule (ẇ only inside the segment), and no heap in any branch.
#include "app/flight/flight_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/allocation/radial_geometry.hpp"
#include "core/control/pd_controller.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::flight {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kAlloc = 5 * kMs;

RigidBodyParams model() {
  RigidBodyParams m;
  m.mass_kg = 4.5;
  m.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return m;
}

PlatformGeometry geometry() {
  RadialLayout L;  // the paper's hexagonal dodecacopter, as config/omav.yaml
  RotorModel r;
  return radial_geometry(L, r, 3.0);
}

// Plans the hover wrench with a constant rate over a short segment; can be told to fail.
class ScriptedController final : public WrenchController {
 public:
  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override {
    ++calls;
    last = in;
    out.t0_s = in.t_s;
    out.w0 = hover_wrench(model(), in.x.q_WB);
    out.wdot = wdot;
    out.segment_s = segment_s;
    out.valid = true;
    return status;
  }
  const char* name() const noexcept override { return "scripted"; }
  ControllerStatus status{ControllerStatus::kOk};
  Vec6 wdot{Vec6::Zero()};
  double segment_s{0.01};
  int calls{0};
  ControllerInput last;
};

// Records what the step asked of it; its gate accepts unless told otherwise.
class RecordingObserver final : public DisturbanceObserver {
 public:
  void predict(const Wrench&, double dt_s) noexcept override {
    ++predicts;
    last_dt_s = dt_s;
  }
  bool update(const RigidBodyState& z) noexcept override { return update_with_age(z, 0.0); }
  bool update_with_age(const RigidBodyState&, double age_s) noexcept override {
    ++updates;
    last_age_s = age_s;
    return accept_pose;
  }
  bool pose_accepted() const noexcept override { return accept_pose; }
  bool resync(const RigidBodyState&) noexcept override {
    ++resyncs;
    return true;
  }
  Disturbance estimate() const noexcept override { return Disturbance{}; }
  void reset(const RigidBodyState&) noexcept override { ++resets; }
  const char* name() const noexcept override { return "recording"; }
  ObserverHealth health() const noexcept override { return {}; }
  bool accept_pose{true};
  int predicts{0}, updates{0}, resyncs{0}, resets{0};
  double last_dt_s{-1.0}, last_age_s{-1.0};
};

class RecordingOutput final : public hal::ActuatorOutput {
 public:
  hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override {
    last = cmd;
    ++writes;
    return fail ? hal::OutputStatus::kBusError : hal::OutputStatus::kOk;
  }
  hal::ActuatorCommand last;
  int writes{0};
  bool fail{false};
};

class HoverReference final : public Reference {
 public:
  ReferencePoint evaluate(double) const noexcept override { return ReferencePoint{}; }
  const char* name() const noexcept override { return "hover"; }
};

FailsafeParams failsafe() {
  FailsafeParams p;  // as config/omav.yaml
  p.stale_state_periods = 3;
  p.nmpc_bad_cycles = 5;
  p.actuator_error_cycles = 10;
  p.actuator_disarm_cycles = 200;
  p.hold_timeout_s = 1.0;
  p.recovery_cycles = 100;
  return p;
}

// A vehicle in lock-step: samples every 5 ms, control every 10 ms, allocation every 5 ms.
struct Rig {
  Allocator allocator{geometry()};
  ScriptedController ctrl;
  PdController pd{model(), PdGains{}, WrenchLimits{}};
  RecordingObserver obs;
  RecordingOutput out;
  HoverReference ref;
  FlightStep step;
  std::int64_t now{0};
  std::uint32_t seq{0};
  bool send_samples{true};
  bool nan_samples{false};
  std::int64_t stamp_offset_ns{0};
  TrajectoryMsg msg;
  bool msg_new{false};
  AllocationOutput last;

  static FlightStepParams params(std::int64_t grid) {
    FlightStepParams p;
    p.failsafe = failsafe();
    p.model = model();
    p.takeoff_grid_ns = grid;
    return p;
  }
  explicit Rig(bool with_observer = true, std::int64_t grid = 0)
      : step(params(grid), FlightParts{&ctrl, with_observer ? &obs : nullptr, &pd, &allocator, &ref, &out, nullptr}) {}

  hal::StateMeasurement sample() {
    hal::StateMeasurement m;
    m.stamp_ns = now + stamp_offset_ns;
    m.seq = ++seq;
    m.valid = true;
    m.x.p_W_m = Vec3(0.0, 0.0, 1.0);
    if (nan_samples) m.x.p_W_m.x() = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  // One 5 ms tick: sample, control (every other tick), allocation.
  AllocationOutput tick(Command c = Command::kNone) {
    if (send_samples) step.observe(now, sample());
    if ((now / kAlloc) % 2 == 0) {
      msg = step.control(now, step.estimate()).msg;
      step.prepare_control();
      msg_new = true;
    }
    AllocationInput in;
    in.trajectory = msg_new ? &msg : nullptr;
    in.command = c;
    last = step.allocate(now, in);
    msg_new = false;
    now += kAlloc;
    return last;
  }
  void take_off() {
    tick(Command::kArm);
    ASSERT_EQ(last.status.mode, FlightMode::kArmed);
    tick(Command::kTrack);
    ASSERT_TRUE(last.took_off);
    ASSERT_EQ(last.status.mode, FlightMode::kTracking);
  }
  // Ticks until the step's source differs from `src` (at most n); returns the count.
  int ticks_while(ControlSource src, int n) {
    int k = 0;
    while (k < n && tick().source == src) ++k;
    return k;
  }
};

TEST(FlightStep, TakesOffAtTheNextAllocationTickAndHoldsHoverUntilTheFirstPlan) {
  Rig r;
  r.tick(Command::kArm);
  EXPECT_EQ(r.last.source, ControlSource::kIdle);
  EXPECT_EQ(r.ctrl.calls, 0) << "no planning on the ground";
  const std::int64_t track_at = r.now;  // 5 ms: not a control tick (those are every 10 ms)
  r.tick(Command::kTrack);
  ASSERT_TRUE(r.last.took_off);
  EXPECT_EQ(r.last.status.takeoff_ns, track_at + kAlloc);  // the next allocation tick
  EXPECT_FALSE(r.last.log_valid) << "log.csv starts at take-off";
  // Hover wrench (no plan of this flight yet): f_B = m g along +z at identity attitude.
  EXPECT_NEAR(r.last.tick.w_cmd.f_B_N.z(), 4.5 * kGravity_m_s2, 1e-9);
  EXPECT_EQ(r.ctrl.calls, 0);
  r.tick();  // take-off instant: a control tick, the first plan, applied at once
  EXPECT_EQ(r.ctrl.calls, 1);
  EXPECT_DOUBLE_EQ(r.ctrl.last.t_s, 0.0) << "controllers see flight time";
  ASSERT_TRUE(r.last.log_valid);
  EXPECT_DOUBLE_EQ(r.last.log.t_s, 0.0);
  EXPECT_EQ(r.obs.resets, 1) << "the observer starts at take-off";
}

TEST(FlightStep, TakeOffIsFlooredToASimulatedWorldsSampleGrid) {
  Rig r(true, 5 * kMs);
  r.now = 3 * kMs;  // off the grid
  r.tick(Command::kArm);
  r.tick(Command::kTrack);  // at 8 ms: next tick 13 ms, floored to 10 ms
  ASSERT_TRUE(r.last.took_off);
  EXPECT_EQ(r.last.status.takeoff_ns, 10 * kMs);
}

TEST(FlightStep, GatingWithholdsStaleFutureInvalidAndGatedSamples) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 4; ++k) r.tick();
  const AllocationStatus s0 = r.last.status;
  EXPECT_EQ(s0.samples_withheld, 0u);

  r.stamp_offset_ns = -31 * kMs;  // older than 3 NMPC periods on arrival
  r.tick();
  EXPECT_EQ(r.last.status.withheld_stale, 1u);
  r.stamp_offset_ns = 6 * kMs;  // beyond the 5 ms future tolerance
  r.tick();
  EXPECT_EQ(r.last.status.withheld_future, 1u);
  r.stamp_offset_ns = 0;
  r.nan_samples = true;
  r.tick();
  EXPECT_EQ(r.last.status.withheld_invalid, 1u);
  r.nan_samples = false;
  r.obs.accept_pose = false;  // the observer's chi-square gate refuses the pose
  r.tick();
  EXPECT_EQ(r.last.status.withheld_gate, 1u);
  EXPECT_EQ(r.last.status.samples_withheld, 4u);
  // Four withheld samples in a row: 20 ms without a fresh one, still within the 30 ms rule.
  EXPECT_EQ(r.last.status.mode, FlightMode::kTracking);
  r.obs.accept_pose = true;
  r.tick();
  EXPECT_EQ(r.step.estimate().m.seq, r.seq) << "a good sample goes on again";
  EXPECT_EQ(r.last.status.samples_withheld, 4u);
  // A repeat of the same seq is not a new sample.
  const hal::StateMeasurement again = r.step.estimate().m;
  r.step.observe(r.now, again);
  EXPECT_EQ(r.step.allocate(r.now, {}).status.samples_new, r.last.status.samples_new);
}

// A late tick (its thread woke 9 ms after the scheduled `now`) reads a sample stamped after
// `now`: by the read time it is fresh, not "from the future". Without read_ns the same sample
// would be withheld as future-stamped, and the failsafe would see an unusable state.
TEST(FlightStep, ALateTickJudgesTheSampleAgeAtItsReadTimeNotItsScheduledTime) {
  for (const bool with_read_time : {true, false}) {
    Rig r;
    r.take_off();
    for (int k = 0; k < 4; ++k) r.tick();
    hal::StateMeasurement m = r.sample();
    m.stamp_ns = r.now + 8 * kMs;  // taken while the tick was late
    AllocationInput in;
    in.sample = &m;
    if (with_read_time) in.read_ns = r.now + 9 * kMs;
    const AllocationOutput o = r.step.allocate(r.now, in);
    if (with_read_time) {
      EXPECT_EQ(o.status.withheld_future, 0u);
      EXPECT_EQ(r.step.estimate().m.seq, m.seq) << "the sample goes on to the controllers";
      EXPECT_EQ(o.status.mode, FlightMode::kTracking);
    } else {
      EXPECT_EQ(o.status.withheld_future, 1u) << "the negative control: judged at the scheduled time";
    }
  }
}

TEST(FlightStep, ObserverPredictsToEachStampAndResyncsAfterAGap) {
  Rig r;
  r.take_off();
  r.tick();
  r.tick();
  EXPECT_NEAR(r.obs.last_dt_s, 0.005, 1e-12) << "predict from the last sample to this one's stamp";
  EXPECT_NEAR(r.obs.last_age_s, 0.0, 1e-12);
  const int predicts = r.obs.predicts;
  // 4 allocation periods without a sample is no gap yet; 5 is.
  r.send_samples = false;
  for (int k = 0; k < 3; ++k) r.tick();
  r.send_samples = true;
  r.tick();
  EXPECT_NEAR(r.obs.last_dt_s, 0.020, 1e-12);
  EXPECT_EQ(r.obs.resyncs, 0);
  EXPECT_EQ(r.obs.predicts, predicts + 1);
  r.send_samples = false;
  for (int k = 0; k < 4; ++k) r.tick();
  r.send_samples = true;
  r.tick();
  EXPECT_EQ(r.obs.resyncs, 1) << "25 ms gap > 4 allocation periods: resync, no predict across it";
  EXPECT_EQ(r.obs.predicts, predicts + 1);
}

TEST(FlightStep, StaleStateEntersFailsafeHoldsHoverThenPdRecoversToNmpc) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 10; ++k) r.tick();
  r.send_samples = false;
  int k = 0;
  while (r.tick().source == ControlSource::kNmpc && k < 100) ++k;
  // The last sample was at t; at t + 35 ms it is older than 30 ms: the 7th tick without one.
  EXPECT_EQ(k, 6);
  EXPECT_EQ(r.last.source, ControlSource::kHoverHold);
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kStateStale);
  r.send_samples = true;
  EXPECT_EQ(r.tick().source, ControlSource::kPd);
  const int pd = r.ticks_while(ControlSource::kPd, 1000);
  EXPECT_EQ(pd, 98) << "recovery_cycles = 100 healthy ticks: the first PD tick and 98 more, then NMPC";
  EXPECT_EQ(r.last.source, ControlSource::kNmpc);
  EXPECT_EQ(r.last.status.recoveries, 1u);
}

TEST(FlightStep, OneFutureStampedSampleThenSilenceIsTheStaleFailsafe) {
  // Issue 15: one sample an hour ahead, then nothing: without a lower bound on the age it
  // would be "fresh" for an hour and switch the failsafe off.
  Rig r;
  r.take_off();
  for (int k = 0; k < 10; ++k) r.tick();
  r.stamp_offset_ns = 3600'000 * kMs;
  r.tick();
  EXPECT_EQ(r.last.status.withheld_future, 1u);
  r.send_samples = false;
  int k = 1;
  while (r.tick().source == ControlSource::kNmpc && k < 100) ++k;
  EXPECT_LE(k, 7) << "within the stale time (30 ms) of the last good sample";
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kStateStale);
  // The far past: the same.
  Rig p;
  p.take_off();
  for (int j = 0; j < 10; ++j) p.tick();
  p.stamp_offset_ns = std::numeric_limits<std::int64_t>::min() / 2;
  p.tick();
  EXPECT_EQ(p.last.status.withheld_stale, 1u);
  p.send_samples = false;
  k = 1;
  while (p.tick().source == ControlSource::kNmpc && k < 100) ++k;
  EXPECT_LE(k, 7);
  EXPECT_EQ(p.last.status.reason, FailsafeReason::kStateStale);
}

TEST(FlightStep, NanStreamIsStateInvalidAndDisarmsAfterTheHoldTimeout) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 10; ++k) r.tick();
  r.nan_samples = true;
  EXPECT_EQ(r.tick().source, ControlSource::kNmpc) << "one withheld sample is no failsafe";
  while (r.tick().source == ControlSource::kNmpc) {
  }
  EXPECT_EQ(r.last.source, ControlSource::kHoverHold);
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kStateInvalid);
  const int hold = r.ticks_while(ControlSource::kHoverHold, 1000);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
  EXPECT_EQ(r.last.status.mode, FlightMode::kDisarmed);
  EXPECT_NEAR(hold, 199, 1) << "hold_timeout_s 1.0 at 5 ms";
  EXPECT_FALSE(r.last.tick.cmd.armed);
  EXPECT_FALSE(r.last.status.flying);
}

TEST(FlightStep, FailingControllerHandsToPdAndRecovers) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 10; ++k) r.tick();
  r.ctrl.status = ControllerStatus::kFailed;
  int k = 0;
  while (r.tick().source == ControlSource::kNmpc && k < 100) ++k;
  // > 5 bad control cycles (10 ms each): the 6th failure, ~11-12 allocation ticks.
  EXPECT_GE(k, 10);
  EXPECT_LE(k, 12);
  EXPECT_EQ(r.last.source, ControlSource::kPd);
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kNmpcUnhealthy);
  r.ctrl.status = ControllerStatus::kOk;
  EXPECT_LE(r.ticks_while(ControlSource::kPd, 1000), 100);
  EXPECT_EQ(r.last.source, ControlSource::kNmpc);
}

TEST(FlightStep, RefusedControlInputCountsAsABadCycle) {
  // Issue 15: the control half refusing its input (here: the estimate's sample is 40 ms old
  // while the allocation half is not told) is a bad cycle, not a healthy one.
  Rig r;
  r.take_off();
  StateEstimate e = r.step.estimate();
  e.m.stamp_ns = r.now - 40 * kMs;
  ControlOutput o = r.step.control(r.now, e);
  EXPECT_FALSE(o.tick.state_ok);
  EXPECT_EQ(o.msg.bad_streak, 1);
  EXPECT_EQ(o.status.refused_inputs, 1u);
  o = r.step.control(r.now + 10 * kMs, e);
  EXPECT_EQ(o.msg.bad_streak, 2);
}

TEST(FlightStep, SilentControlHalfCountsAsUnhealthy) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 4; ++k) r.tick();
  // The control half stops publishing: allocate without trajectories.
  int k = 0;
  for (; k < 100; ++k) {
    r.step.observe(r.now, r.sample());
    r.last = r.step.allocate(r.now, {});
    r.now += kAlloc;
    if (r.last.source != ControlSource::kNmpc) break;
  }
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kNmpcUnhealthy);
  EXPECT_GE(k, 10);  // > 5 control periods of silence
  EXPECT_LE(k, 13);
}

TEST(FlightStep, ActuatorErrorsEnterFailsafeAndDisarmWhenTheyPersist) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 4; ++k) r.tick();
  r.out.fail = true;
  const int nmpc = r.ticks_while(ControlSource::kNmpc, 100);
  EXPECT_EQ(nmpc, 10) << "actuator_error_cycles = 10";
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kActuatorError);
  // The failsafe lands (docs/flight-modes.md); this rig's vehicle does not move, so the
  // descending reference leaves it behind: touchdown, disarm (the disarm after
  // actuator_disarm_cycles persisting errors: flight_modes_test.cpp, failsafe_test.cpp).
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kActuatorFailsafe);
  r.ticks_while(ControlSource::kPd, 1000);
  EXPECT_EQ(r.last.status.mode, FlightMode::kDisarmed);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
  EXPECT_GE(r.last.status.output_errors, 100u);
  r.out.fail = false;
  EXPECT_EQ(r.tick().source, ControlSource::kZero) << "latched until re-armed";
}

TEST(FlightStep, ShutdownAndDisarmGiveZeroRotorsAndANewArmIsANewFlight) {
  Rig r;
  r.take_off();
  for (int k = 0; k < 4; ++k) r.tick();
  r.tick(Command::kDisarm);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
  for (int k = 0; k < r.out.last.n_rotors; ++k) EXPECT_EQ(r.out.last.rotor_speed_rad_s[static_cast<std::size_t>(k)], 0.0);
  EXPECT_FALSE(r.last.status.flying);
  r.take_off();
  EXPECT_EQ(r.last.status.flight, 2u);
  const int calls = r.ctrl.calls;
  while (r.ctrl.calls == calls) r.tick();
  EXPECT_GE(r.ctrl.last.t_s, 0.0) << "flight time restarts at the new take-off";
  EXPECT_LE(r.ctrl.last.t_s, 0.005 + 1e-12);
  AllocationInput in;
  in.shutdown = true;
  EXPECT_EQ(r.step.allocate(r.now, in).source, ControlSource::kZero);
  EXPECT_EQ(r.step.allocate(r.now + kAlloc, {}).status.mode, FlightMode::kDisarmed);
}

TEST(FlightStep, WrenchRateIsAppliedOnlyInsideTheSegmentAndLoggedAsApplied) {
  Rig r;
  r.ctrl.wdot << 1.0, -2.0, 3.0, 0.1, -0.2, 0.3;
  r.ctrl.segment_s = 0.004;  // shorter than an allocation period
  r.take_off();
  r.tick();  // take-off instant: control tick, plan at t = 0, applied at tau = 0
  EXPECT_EQ(r.last.tick.wdot_applied, r.ctrl.wdot);
  EXPECT_EQ(r.last.log.wrench_rate_cmd, r.ctrl.wdot);
  r.tick();  // tau = 5 ms > 4 ms segment: held, no rate
  EXPECT_EQ(r.last.tick.wdot_applied, Vec6::Zero());
  EXPECT_EQ(r.last.log.wrench_rate_cmd, Vec6::Zero());
  // The wrench is held at the segment's end: w0 + ẇ·segment.
  const Vec6 w_end = hover_wrench(model(), Quat::Identity()).stacked() + r.ctrl.wdot * 0.004;
  EXPECT_NEAR((r.last.tick.w_cmd.stacked() - w_end).norm(), 0.0, 1e-9);
  r.ctrl.segment_s = 0.01;
  r.tick();  // new plan at 10 ms, tau = 0
  r.tick();  // tau = 5 ms < 10 ms: inside
  EXPECT_EQ(r.last.log.wrench_rate_cmd, r.ctrl.wdot);
}

TEST(FlightStep, EveryBranchIsHeapFree) {
  Rig r;
  r.take_off();
  omav::test::HeapGuard g;
  for (int k = 0; k < 20; ++k) r.tick();               // NMPC
  r.send_samples = false;
  for (int k = 0; k < 20; ++k) r.tick();               // stale: hover hold
  r.send_samples = true;
  for (int k = 0; k < 20; ++k) r.tick();               // PD
  r.ctrl.status = ControllerStatus::kFailed;
  for (int k = 0; k < 20; ++k) r.tick();               // NMPC unhealthy
  r.out.fail = true;
  for (int k = 0; k < 250; ++k) r.tick();              // actuator error, disarm
  EXPECT_EQ(r.last.status.mode, FlightMode::kDisarmed);
  EXPECT_GT(r.last.status.hold_ticks, 0u);
  EXPECT_GT(r.last.status.pd_ticks, 0u);
  EXPECT_EQ(g.count(), 0u);
}

}  // namespace
}  // namespace omav::flight
